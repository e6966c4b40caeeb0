# components/explorer: the exploration flow chart (plain frontier mode in this issue).
ralc_add_core_library(ralc_explorer_core
  SOURCES core/explorer.cc
  DEPS ralc_common_core ralc_pose_graph_core)

if(RALC_BUILD_TESTS)
  ralc_add_test(explorer_core_test
    SOURCES test/explorer_test.cc
    DEPS ralc_explorer_core ralc_test_support)
endif()

ralc_add_library(ralc_explorer_node
  SOURCES node/explorer_node.cc
  DEPS ralc_explorer_core ralc_map_inputs ralc_snapshot_responder ralc_runtime nlohmann_json::nlohmann_json)
ralc_add_executable(ralc_explorer SOURCES explorer_main.cc DEPS ralc_explorer_node)
