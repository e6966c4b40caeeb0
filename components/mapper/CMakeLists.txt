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

if(RALC_BUILD_TESTS)
  # The node in the test's process, over DDS (in-process participants on its own domain).
  ralc_add_test(mapper_node_test
    SOURCES test/mapper_node_test.cc
    DEPS ralc_mapper_node ralc_test_support
    LABELS dds
    DOMAIN 68
    DOMAIN_COUNT 1
    TIMEOUT 120)
endif()
