# components/explorer: the exploration flow chart (plain frontier mode in this issue).
ralc_add_core_library(ralc_explorer_core
  SOURCES core/explorer.cc
  DEPS ralc_common_core ralc_pose_graph_core)

if(RALC_BUILD_TESTS)
  ralc_add_test(explorer_core_test
    SOURCES test/explorer_test.cc
    DEPS ralc_explorer_core ralc_test_support)
endif()
