# The `ralc` umbrella CLI.
ralc_add_executable(ralc
  SOURCES ralc_main.cc cmd_version.cc cmd_launch.cc cmd_profile.cc cmd_sim.cc cmd_pgo.cc cmd_eval.cc cmd_explore.cc cmd_checkpoint.cc cmd_topic.cc cmd_record.cc cmd_map.cc cmd_view.cc cmd_doctor.cc cmd_ctl.cc cmd_security.cc bench_dds.cc bench_sim.cc bench_pgo.cc bench_marginalize.cc bench_explore.cc bench_faults.cc bench_planners.cc
  DEPS ralc_launch_dds ralc_monitor_dds ralc_dds ralc_sim_core ralc_pose_graph_core ralc_evaluation_core ralc_checkpointer_core ralc_mapper_core ralc_map_inputs ralc_navigator_core ralc_frontier_planner_core ralc_security_core CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp)
# cpp-httplib (Debian's libcpp-httplib-dev: the split header and its shared library) for `ralc view`.
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
find_library(HTTPLIB_LIBRARY cpp-httplib REQUIRED)
target_include_directories(ralc SYSTEM PRIVATE ${HTTPLIB_INCLUDE_DIR})
target_link_libraries(ralc PRIVATE ${HTTPLIB_LIBRARY})
target_compile_definitions(ralc PRIVATE RALC_SOURCE_CONFIG_DIR="${CMAKE_SOURCE_DIR}/deploy/config"
  RALC_VERSION="${PROJECT_VERSION}" RALC_GIT_COMMIT="${RALC_GIT_COMMIT}" RALC_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
