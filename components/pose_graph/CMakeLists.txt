# components/pose_graph: the SLAM back end.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)

ralc_add_core_library(ralc_pose_graph_core
  SOURCES core/graph.cc core/io.cc core/initialization.cc core/optimizer.cc core/plain_solver.cc core/marginalization.cc
  DEPS ralc_common_core Eigen3::Eigen Ceres::ceres)

if(RALC_BUILD_TESTS)
  ralc_add_test(pose_graph_core_test
    SOURCES test/se2_cost_test.cc test/io_test.cc test/optimizer_test.cc test/marginalization_test.cc
    DEPS ralc_pose_graph_core ralc_test_support
    TIMEOUT 300)
endif()
