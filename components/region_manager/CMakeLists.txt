# components/region_manager: the exploration's regions (paper, "Region Definition", "Region Based Exploration").
ralc_add_core_library(ralc_region_manager_core
  SOURCES core/checkpoint_requests.cc core/region.cc core/region_manager.cc core/region_manager_checkpoint.cc
  DEPS ralc_common_core ralc_checkpoint_proto)

if(RALC_BUILD_TESTS)
  ralc_add_test(region_manager_core_test
    SOURCES test/checkpoint_requests_test.cc test/region_test.cc test/region_manager_test.cc
    DEPS ralc_region_manager_core)
endif()

# exploration/regions <-> the core's rectangles and phases, for the region manager and the planners.
ralc_add_library(ralc_region_inputs
  SOURCES node/region_inputs.cc
  DEPS ralc_region_manager_core ralc_idl)

ralc_add_library(ralc_region_manager_node
  SOURCES node/region_manager_node.cc
  DEPS ralc_region_manager_core ralc_region_inputs ralc_map_inputs ralc_snapshot_responder ralc_runtime)
ralc_add_executable(ralc_region_manager SOURCES region_manager_main.cc DEPS ralc_region_manager_node)
