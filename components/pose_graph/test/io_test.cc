#include "components/pose_graph/core/io.h"

#include <gtest/gtest.h>

#include <sstream>

#include "components/common/core/errors.h"

namespace ralc::pose_graph {
namespace {

std::string ErrorOf(const std::string& text) {
  std::istringstream in(text);
  try {
    ReadGraph(in, "g.g2o");
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(GraphIo, ReadsG2oAndKeepsTheInformationLayout) {
  std::istringstream in(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0.1\n# comment\n\n"
      "EDGE_SE2 0 1 1 0 0.1 10 1 2 20 3 30\nFIX 0\n");
  const LoadedGraph g = ReadGraph(in, "a.g2o");
  EXPECT_EQ(g.format, GraphFormat::kG2o);
  ASSERT_EQ(g.graph.num_nodes(), 2u);
  ASSERT_EQ(g.graph.relatives().size(), 1u);
  const auto& I = g.graph.relatives()[0].information;  // xx xy xt yy yt tt
  EXPECT_EQ(I(0, 0), 10);
  EXPECT_EQ(I(0, 1), 1);
  EXPECT_EQ(I(0, 2), 2);
  EXPECT_EQ(I(1, 1), 20);
  EXPECT_EQ(I(1, 2), 3);
  EXPECT_EQ(I(2, 2), 30);
  EXPECT_EQ(I(2, 0), 2);
  EXPECT_TRUE(g.graph.node(0).fixed);
  EXPECT_TRUE(g.without_estimate.empty());
  EXPECT_NEAR(g.graph.Chi2(), 0.0, 1e-20);
}

TEST(GraphIo, ReadsToroWithItsOwnInformationOrder) {
  std::istringstream in("VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0\nEDGE2 0 1 1 0 0 10 1 20 30 2 3\n");
  const LoadedGraph g = ReadGraph(in, "a.graph");
  EXPECT_EQ(g.format, GraphFormat::kToro);
  const auto& I = g.graph.relatives()[0].information;  // xx xy yy tt xt yt
  EXPECT_EQ(I(0, 0), 10);
  EXPECT_EQ(I(0, 1), 1);
  EXPECT_EQ(I(1, 1), 20);
  EXPECT_EQ(I(2, 2), 30);
  EXPECT_EQ(I(0, 2), 2);
  EXPECT_EQ(I(1, 2), 3);
}

TEST(GraphIo, EdgesOnlyAreValid) {
  std::istringstream in("EDGE_SE2 5 6 1 0 0 1 0 0 1 0 1\nEDGE_SE2 6 7 1 0 0 1 0 0 1 0 1\n");
  const LoadedGraph g = ReadGraph(in, "e.g2o");
  EXPECT_EQ(g.graph.num_nodes(), 3u);
  EXPECT_EQ(g.without_estimate, (std::set<NodeId>{5, 6, 7}));
  EXPECT_EQ(g.graph.relatives()[0].kind, FactorKind::kOdometry);
}

TEST(GraphIo, RoundTripsThroughBothFormats) {
  std::istringstream in(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1.25 -0.5 0.3\nVERTEX_SE2 2 2 1 -2.5\n"
      "EDGE_SE2 0 1 1.2 -0.4 0.31 10 1 2 20 3 30\nEDGE_SE2 0 2 2 1 -2.5 5 0 0 5 0 50\n");
  const LoadedGraph a = ReadGraph(in, "a.g2o");
  for (auto format : {GraphFormat::kG2o, GraphFormat::kToro}) {
    std::stringstream out;
    WriteGraph(a.graph, out, format);
    const LoadedGraph b = ReadGraph(out, "b");
    EXPECT_EQ(b.format, format);
    ASSERT_EQ(b.graph.relatives().size(), 2u);
    EXPECT_TRUE(b.graph.relatives()[0].information.isApprox(a.graph.relatives()[0].information));
    EXPECT_DOUBLE_EQ(b.graph.node(1).pose.x, 1.25);
    EXPECT_DOUBLE_EQ(b.graph.Chi2(), a.graph.Chi2());
    EXPECT_EQ(b.graph.relatives()[1].kind, FactorKind::kLoopClosure);
  }
}

TEST(GraphIo, MalformedLinesNameTheirLine) {
  EXPECT_NE(ErrorOf("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 zero 0\n").find("g.g2o:2: VERTEX_SE2: not a number: 'zero'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_SE2 0 0 0\n").find("g.g2o:1: VERTEX_SE2 needs 3 numbers, got 2"), std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0\n").find("g.g2o:2: EDGE_SE2 needs 9 numbers"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf("EDGE_SE2 0 1 1 0 0 -1 0 0 1 0 1\n").find("g.g2o:1: EDGE_SE2: information is not positive definite"),
      std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_XY 3 1 2\n").find("g.g2o:1: unknown record 'VERTEX_XY'"), std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_SE2 0 0 0 0\nVERTEX2 1 0 0 0\n").find("g.g2o:2: mixes g2o and TORO"), std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_SE2 -4 0 0 0\n").find("bad node id '-4'"), std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_SE2 0 0 0 0 7\n").find("unexpected '7'"), std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 0 1 1 1\n").find("defined twice"), std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 0 1 0 0 1 0 0 1 0 1\n").find("edge from a node to itself"),
            std::string::npos);
  EXPECT_NE(ErrorOf("# nothing\n").find("no vertices or edges"), std::string::npos);
  EXPECT_NE(ErrorOf("VERTEX_SE2 0 0 0 0\nFIX 9\n").find("FIX of unknown node 9"), std::string::npos);
  EXPECT_THROW(ReadGraphFile("/nonexistent.g2o"), common::InputError);
}

TEST(KeyframesCsv, WritesTheHeaderAndOneRowPerKeyframeAtFullPrecision) {
  const std::string csv = KeyframesCsv({{3, 1500000000, Pose2{1.25, -0.5, 0.123456789}}, {7, 2000000000, Pose2{}}});
  EXPECT_EQ(csv,
            "id,stamp_ns,x,y,yaw\n"
            "3,1500000000,1.25,-0.5,0.123456789\n"
            "7,2000000000,0,0,0\n");
  EXPECT_EQ(KeyframesCsv({}), "id,stamp_ns,x,y,yaw\n");
}

}  // namespace
}  // namespace ralc::pose_graph
