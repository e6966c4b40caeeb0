# components/alc_planner: active loop closure (paper, "Active Loop Closure"): the uncertainty reduction
# of a hypothetical loop closure between the robot and a candidate.
ralc_add_core_library(ralc_alc_planner_core
  SOURCES core/uncertainty.cc core/candidates.cc
  DEPS ralc_common_core ralc_pose_graph_core)

if(RALC_BUILD_TESTS)
  ralc_add_test(alc_planner_core_test
    SOURCES test/alc_planner_test.cc
    DEPS ralc_alc_planner_core)
endif()

ralc_add_library(ralc_alc_planner_node
  SOURCES node/alc_node.cc
  DEPS ralc_alc_planner_core ralc_grid_core ralc_map_inputs ralc_region_inputs ralc_runtime)
ralc_add_executable(ralc_alc_planner SOURCES alc_planner_main.cc DEPS ralc_alc_planner_node)
