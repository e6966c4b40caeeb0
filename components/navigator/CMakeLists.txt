# components/navigator: goal -> path on the inflated map -> velocity commands within diff-drive limits.
ralc_add_core_library(ralc_navigator_core
  SOURCES core/navigator.cc core/teleop_keys.cc
  DEPS ralc_common_core ralc_grid_core ralc_pose_graph_core)
if(RALC_BUILD_TESTS)
  ralc_add_test(navigator_core_test
    SOURCES test/navigator_test.cc
    DEPS ralc_navigator_core ralc_sim_core ralc_test_support
    TIMEOUT 120)
endif()

ralc_add_library(ralc_navigator_node
  SOURCES node/navigator_node.cc
  DEPS ralc_navigator_core ralc_map_inputs ralc_runtime)
ralc_add_executable(ralc_navigator SOURCES navigator_main.cc DEPS ralc_navigator_node)
