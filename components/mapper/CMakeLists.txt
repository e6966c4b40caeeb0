# components/mapper: the global occupancy map from submaps at optimized keyframe poses.
ralc_add_core_library(ralc_mapper_core
  SOURCES core/global_map.cc core/global_map_checkpoint.cc
  DEPS ralc_common_core ralc_grid_core ralc_pose_graph_core ralc_checkpointer_core)

if(RALC_BUILD_TESTS)
  ralc_add_test(mapper_core_test
    SOURCES test/global_map_test.cc
    DEPS ralc_mapper_core ralc_sensing_core ralc_sim_core ralc_test_support
    TIMEOUT 300)
endif()

ralc_add_library(ralc_mapper_node
  SOURCES node/mapper_node.cc
  DEPS ralc_mapper_core ralc_snapshot_responder ralc_runtime)
ralc_add_executable(ralc_mapper SOURCES mapper_main.cc DEPS ralc_mapper_node)
