# components/launch: `ralc launch` — process supervision for one host.
ralc_add_core_library(ralc_launch_core
  SOURCES core/stack.cc core/process.cc core/launcher.cc
  DEPS ralc_common_core)
ralc_add_library(ralc_launch_dds
  SOURCES node/dds_heartbeats.cc
  DEPS ralc_launch_core ralc_dds)

if(RALC_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/stack_test.cc)
  ralc_add_test(launch_core_test
    SOURCES test/stack_test.cc test/process_test.cc
    DEPS ralc_launch_core)
endif()
