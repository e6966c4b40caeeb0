# components/pose_graph: the SLAM back end.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
# CHOLMOD directly (the chordal initialization's and marginalization's linear solves); Ceres uses it too.
find_path(CHOLMOD_INCLUDE_DIR suitesparse/cholmod.h REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)

ralc_add_core_library(ralc_pose_graph_core
  SOURCES core/graph.cc core/io.cc core/initialization.cc core/optimizer.cc core/plain_solver.cc core/marginalization.cc
    core/sparse_cholesky.cc
  DEPS ralc_common_core Eigen3::Eigen Ceres::ceres ${CHOLMOD_LIBRARY})
target_include_directories(ralc_pose_graph_core SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})

# The SLAM back end on top of the core: keyframes, loop closures (with vio's rigid alignment), schedule.
ralc_add_core_library(ralc_pose_graph_backend
  SOURCES backend/backend.cc backend/backend_checkpoint.cc
  DEPS ralc_pose_graph_core ralc_vio_core ralc_checkpoint_proto)

if(RALC_BUILD_TESTS)
  ralc_add_test(pose_graph_backend_test
    SOURCES test/backend_test.cc
    DEPS ralc_pose_graph_backend ralc_sim_core ralc_evaluation_core ralc_test_support
    TIMEOUT 300)
  ralc_add_test(pose_graph_core_test
    SOURCES test/se2_cost_test.cc test/io_test.cc test/optimizer_test.cc test/marginalization_test.cc
    DEPS ralc_pose_graph_core ralc_test_support
    TIMEOUT 300)
endif()

ralc_add_library(ralc_pose_graph_node
  SOURCES node/pose_graph_node.cc
  DEPS ralc_pose_graph_backend ralc_snapshot_responder ralc_runtime nlohmann_json::nlohmann_json)
ralc_add_executable(ralc_pose_graph SOURCES pose_graph_main.cc DEPS ralc_pose_graph_node)

if(RALC_BUILD_TESTS)
  # The node in the test's process, over DDS (in-process participants on its own domain).
  ralc_add_test(pose_graph_node_test
    SOURCES test/pose_graph_node_test.cc
    DEPS ralc_pose_graph_node ralc_test_support
    LABELS dds
    DOMAIN 69
    DOMAIN_COUNT 1
    TIMEOUT 120)
endif()
