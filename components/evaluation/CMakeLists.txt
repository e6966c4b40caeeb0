# components/evaluation: map and trajectory metrics (docs/evaluation.md).
ralc_add_core_library(ralc_evaluation_core
  SOURCES core/bench.cc core/metrics.cc core/plot.cc core/run.cc
  DEPS ralc_common_core ralc_grid_core ralc_pose_graph_core ralc_vio_core ralc_sim_core nlohmann_json::nlohmann_json)

if(RALC_BUILD_TESTS)
  ralc_add_test(evaluation_core_test
    SOURCES test/bench_test.cc test/metrics_test.cc test/plot_test.cc test/run_test.cc
    DEPS ralc_evaluation_core ralc_test_support)
endif()
