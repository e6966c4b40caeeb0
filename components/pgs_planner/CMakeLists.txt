# components/pgs_planner: the pose-graph-stabilizing tour (paper, "Region refinement"): the convex hull
# of the keyframe positions (QuickHull), traversed clockwise then counter-clockwise.
ralc_add_core_library(ralc_pgs_planner_core
  SOURCES core/quickhull.cc core/pgs_planner.cc
  DEPS ralc_common_core)

if(RALC_BUILD_TESTS)
  ralc_add_test(pgs_planner_core_test
    SOURCES test/pgs_planner_test.cc
    DEPS ralc_pgs_planner_core)
endif()

ralc_add_library(ralc_pgs_planner_node
  SOURCES node/pgs_node.cc
  DEPS ralc_pgs_planner_core ralc_map_inputs ralc_region_inputs ralc_runtime)
ralc_add_executable(ralc_pgs_planner SOURCES pgs_planner_main.cc DEPS ralc_pgs_planner_node)
