# components/sensing: per-keyframe OctoMap submaps from depth scans.
find_package(octomap REQUIRED)

ralc_add_core_library(ralc_sensing_core
  SOURCES core/submap_builder.cc
  DEPS ralc_common_core ralc_grid_core ralc_pose_graph_core ${OCTOMAP_LIBRARIES})
target_include_directories(ralc_sensing_core SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})

if(RALC_BUILD_TESTS)
  ralc_add_test(sensing_core_test
    SOURCES test/submap_builder_test.cc
    DEPS ralc_sensing_core ralc_sim_core ralc_test_support
    TIMEOUT 300)
endif()

ralc_add_library(ralc_sensing_node
  SOURCES node/sensing_node.cc
  DEPS ralc_sensing_core ralc_runtime nlohmann_json::nlohmann_json)
ralc_add_executable(ralc_sensing SOURCES sensing_main.cc DEPS ralc_sensing_node)
