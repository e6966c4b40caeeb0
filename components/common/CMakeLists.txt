# components/common: the runtime every component shares. No algorithm code.

# Pure C++: config schema, clocks, timers, status, topics table, statistics. No Fast DDS.
ralc_add_core_library(ralc_common_core
  SOURCES
    core/clock.cc
    core/config.cc
    core/errors.cc
    core/files.cc
    core/logging.cc
    core/payload.cc
    core/process_info.cc
    core/sd_notify.cc
    core/signals.cc
    core/stats.cc
    core/status.cc
    core/timer_queue.cc
  DEPS yaml-cpp spdlog::spdlog Threads::Threads)

# Fast DDS adapters: participant from XML profiles, typed publisher/subscriber, strand.
ralc_add_library(ralc_dds
  SOURCES dds/participant.cc dds/strand.cc dds/log_bridge.cc dds/status_conversion.cc dds/sensor_conversion.cc dds/message_checks.cc
  DEPS ralc_common_core ralc_security_core ralc_idl fastrtps)
target_compile_definitions(ralc_dds PRIVATE RALC_SOURCE_PROFILE_DIR="${CMAKE_SOURCE_DIR}/deploy/profiles")

# Component runner: flags, config, clock, heartbeat, signals, clean shutdown.
ralc_add_library(ralc_runtime
  SOURCES runtime/component.cc runtime/node_context.cc runtime/lockstep_client.cc runtime/rejoin_wait.cc
  DEPS ralc_dds CLI11::CLI11)
# Heartbeats name the build (ralc doctor compares versions and IDL hashes across a domain).
target_compile_definitions(ralc_runtime PRIVATE RALC_VERSION="${PROJECT_VERSION}" RALC_GIT_COMMIT="${RALC_GIT_COMMIT}")

if(RALC_BUILD_TESTS)
  ralc_add_test(common_core_test
    SOURCES test/config_test.cc test/clock_timer_test.cc test/stats_payload_test.cc test/sd_notify_test.cc
            test/repeat_limiter_test.cc
    DEPS ralc_common_core)
  ralc_add_test(common_dds_test
    SOURCES test/pubsub_test.cc test/runtime_test.cc test/lockstep_client_test.cc test/message_checks_test.cc
            test/rejoin_wait_test.cc
    DEPS ralc_runtime ralc_test_support
    LABELS dds
    DOMAIN 10)
endif()
