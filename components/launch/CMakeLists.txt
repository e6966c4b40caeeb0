# components/launch: `ralc launch` — process supervision for one host.
ralc_add_core_library(ralc_launch_core
  SOURCES core/stack.cc core/process.cc core/launcher.cc core/output_queue.cc core/shm_janitor.cc
          core/profile_maker.cc
  DEPS ralc_common_core)
ralc_add_library(ralc_launch_dds
  SOURCES node/dds_heartbeats.cc
  DEPS ralc_launch_core ralc_dds)

if(RALC_BUILD_TESTS)
  ralc_add_test(launch_core_test
    SOURCES test/stack_test.cc test/process_test.cc test/shm_janitor_test.cc test/profile_maker_test.cc
            test/output_queue_test.cc
    DEPS ralc_launch_core ralc_test_support)
  # Real child processes, scripted heartbeats (no DDS).
  ralc_add_test(launcher_test
    SOURCES test/launcher_test.cc
    DEPS ralc_launch_core ralc_test_support
    LABELS multiprocess)
endif()
