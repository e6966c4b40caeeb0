# components/frontier_planner: frontiers of the global map (WFD), clusters, the paper's cost (eq. 1).
ralc_add_core_library(ralc_frontier_planner_core
  SOURCES core/frontier_planner.cc
  DEPS ralc_common_core ralc_grid_core ralc_pose_graph_core)

if(RALC_BUILD_TESTS)
  ralc_add_test(frontier_planner_core_test
    SOURCES test/frontier_planner_test.cc
    DEPS ralc_frontier_planner_core ralc_test_support)
endif()

ralc_add_library(ralc_frontier_planner_node
  SOURCES node/frontier_node.cc
  DEPS ralc_frontier_planner_core ralc_map_inputs ralc_region_inputs ralc_runtime)
ralc_add_executable(ralc_frontier_planner SOURCES frontier_planner_main.cc DEPS ralc_frontier_planner_node)
