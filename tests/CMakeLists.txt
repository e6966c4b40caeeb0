# Cross-component tests: multi-process runs of real binaries, bad input, shipped configuration files,
# documentation and layering rules.

ralc_add_library(ralc_test_support SOURCES support/harness.cc DEPS ralc_launch_core)
target_compile_definitions(ralc_test_support PRIVATE
  RALC_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RALC_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")

# Two real processes exchange N checked messages; `ralc launch` restarts a killed child.
ralc_add_test(multiprocess_test
  SOURCES multiprocess_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 180
  DOMAIN 20)

# Every bad-input case exits with code 2 and one line naming the file and key, starting nothing.
ralc_add_test(bad_input_test
  SOURCES bad_input_test.cc
  DEPS ralc_test_support
  LABELS multiprocess
  DOMAIN 30)

# Every shipped YAML (stacks, component configs) and XML profile loads; topics are documented.
ralc_add_test(config_files_test
  SOURCES config_files_test.cc
  DEPS ralc_test_support ralc_dds
  DOMAIN 40)

# `ralc bench dds` end to end, short: the JSON line is there and the ratios are sane.
ralc_add_test(bench_dds_smoke_test
  SOURCES bench_dds_smoke_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 180
  DOMAIN 50)

# Cores never include Fast DDS or generated IDL headers.
add_test(NAME core_layering_test
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_layering.cmake)
set_tests_properties(core_layering_test PROPERTIES LABELS unit)

# The default profile sends nothing beyond the loopback (network namespaces; root only, else skipped).
# ralc topic / node / record / play against a 1 MB talker and a listener (docs/cli.md).
ralc_add_test(monitor_cli_test
  SOURCES monitor_cli_test.cc
  DEPS ralc_test_support ralc_monitor_core nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 180
  DOMAIN 75)

# ralc view in headless Chromium against a two_rooms exploration (a screenshot's pixels checked).
find_package(PNG REQUIRED)
ralc_add_test(view_test
  SOURCES view_test.cc
  DEPS ralc_test_support PNG::PNG nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 300
  DOMAIN 5)

ralc_add_test(localhost_only_test
  SOURCES localhost_only_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 120
  DOMAIN 60)

# The simulator as a process: lockstep determinism, real-time factor, teleport and obstacles over DDS.
# ralc_ros2_bridge: ROS 2 names, registered types and contents, read with the ROS 2 types themselves.
ralc_add_test(ros2_bridge_test
  SOURCES ros2_bridge_test.cc
  DEPS ralc_test_support ralc_dds ralc_ros2_idl
  LABELS multiprocess
  TIMEOUT 120
  DOMAIN 95)

# cmake --install into a fresh prefix, and an exploration from the installed tree.
ralc_add_test(install_test
  SOURCES install_test.cc
  DEPS ralc_test_support
  LABELS multiprocess
  TIMEOUT 300
  DOMAIN 55)

ralc_add_test(sim_multiprocess_test
  SOURCES sim_multiprocess_test.cc
  DEPS ralc_test_support ralc_dds
  LABELS multiprocess
  TIMEOUT 240
  DOMAIN 70)

ralc_add_test(slam_multiprocess_test
  SOURCES slam_multiprocess_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 240
  DOMAIN 80)

ralc_add_test(explore_multiprocess_test
  SOURCES explore_multiprocess_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 300
  DOMAIN 85)

# Robot and laptop in two network namespaces (made and removed by the test): a small plan explored through
# a discovery server and with multicast discovery (issue #11). Needs root; skips otherwise.
ralc_add_test(two_host_test
  SOURCES two_host_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 1000
  DOMAIN 90)

# R-ALC end to end: ralc against alcv2 on two_rooms (issue #7).
ralc_add_test(ralc_scenario_test
  SOURCES ralc_scenario_test.cc
  DEPS ralc_test_support ralc_checkpointer_core nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 600
  DOMAIN 15)

# `ralc bench sim` end to end, short.
ralc_add_test(bench_sim_smoke_test
  SOURCES bench_sim_smoke_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  TIMEOUT 120)

# `ralc bench planners`: the planning cycle's timings on a small map, kept storage equal to new.
ralc_add_test(bench_planners_smoke_test
  SOURCES bench_planners_smoke_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  TIMEOUT 120)

# `ralc checkpoint list|inspect|verify` on whole and damaged checkpoint directories (issue #8).
ralc_add_test(checkpoint_cli_test
  SOURCES checkpoint_cli_test.cc
  DEPS ralc_test_support ralc_checkpointer_core
  TIMEOUT 60)

# The paper's recovery scenario (issue #8): clutter during region 2, recovery from the checkpoint.
ralc_add_test(recovery_scenario_test
  SOURCES recovery_scenario_test.cc
  DEPS ralc_test_support ralc_checkpointer_core ralc_evaluation_core ralc_dds nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 900
  DOMAIN 25)

# The checkpointer process SIGKILLed at random moments of its saves, 50 times (issue #8).
ralc_add_test(checkpointer_kill_test
  SOURCES checkpointer_kill_test.cc
  DEPS ralc_test_support ralc_checkpointer_core ralc_snapshot_responder ralc_dds
  LABELS multiprocess
  TIMEOUT 600
  DOMAIN 35)

# `ralc bench explore` end to end, small: two_rooms, one seed, ralc and alcv2 (issue #9's CI smoke bench).
ralc_add_test(bench_explore_smoke_test
  SOURCES bench_explore_smoke_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 600
  DOMAIN 65
  DOMAIN_COUNT 1)

# Fault injection, short: two_rooms R-ALC with vio, navigator and explorer SIGKILLed, restarted, rejoining
# (issue #12; docs/faults.md). The long command is `ralc bench faults --runs 20`.
ralc_add_test(fault_injection_test
  SOURCES fault_injection_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 1000
  DOMAIN 66
  DOMAIN_COUNT 2)

ralc_add_test(ctl_test
  SOURCES ctl_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 400
  DOMAIN 45)
# A free-running (real-time) exploration for two minutes: alone, so that its load does not slow the
# lockstep tests' wall-clock timeouts (recovery_scenario_test saw a second recovery beside it) and theirs
# do not starve its real-time loop.
set_tests_properties(ctl_test PROPERTIES RUN_SERIAL TRUE)

# #12: garbage on every topic while a stack explores (free running): refused, counted, survived. Alone,
# for the same reason as ctl_test. Domains 2..4 (below every other test's).
ralc_add_executable(bad_data_publisher SOURCES bad_data_publisher.cc DEPS ralc_monitor_dds ralc_dds)
set_target_properties(bad_data_publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)
ralc_add_test(bad_data_test
  SOURCES bad_data_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 400
  DOMAIN 2
  DOMAIN_COUNT 3)
set_tests_properties(bad_data_test PROPERTIES RUN_SERIAL TRUE)
add_dependencies(bad_data_test bad_data_publisher)

# #12: DDS Security. A secured stack explores while outsiders (no credentials, another CA, too few
# permissions) join its domain. Domain 1, the last free one (2..99 are taken; 0 is every user's default).
ralc_add_executable(security_probe SOURCES security_probe.cc DEPS ralc_monitor_dds ralc_dds nlohmann_json::nlohmann_json)
set_target_properties(security_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)
ralc_add_test(security_test
  SOURCES security_test.cc
  DEPS ralc_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess
  TIMEOUT 500
  DOMAIN 1
  DOMAIN_COUNT 1)
add_dependencies(security_test security_probe)
