#pragma once

// Initial estimates for a pose graph.

#include <set>

#include "components/pose_graph/core/graph.h"

namespace ralc::pose_graph {

// Chordal initialization (Carlone et al., "Initialization techniques for 3D SLAM", ICRA 2015, in 2D): first
// the rotations, relaxed to unit-free (cos, sin) pairs and solved by one sparse linear least-squares
// problem from every relative rotation (weighted by its theta information), then normalized; then the
// translations, by a second linear solve with those rotations fixed (weighted by the xy information
// rotated into the map frame). Each connected component keeps its anchor (its fixed node, else its lowest id) where it
// is.
void ChordalInitialization(PoseGraph& graph);

// Poses of the nodes in `unknown` composed along a breadth-first spanning tree of the relative factors from
// nodes with a known pose (for graphs read without vertices and --init file).
void SpanningTreeInitialization(PoseGraph& graph, const std::set<NodeId>& unknown);

// The connected components of the factor graph, each as its node ids (ascending).
std::vector<std::vector<NodeId>> ConnectedComponents(const PoseGraph& graph);

// The gauge anchor of each component: its first fixed node, else its lowest id.
std::vector<NodeId> ChooseAnchors(const PoseGraph& graph);

}  // namespace ralc::pose_graph
