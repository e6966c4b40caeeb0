# sim_bridge: the Box2D world every other component is tested against.
find_package(box2d 2.4 REQUIRED)
find_package(PNG REQUIRED)

ralc_add_core_library(ralc_sim_core
  SOURCES core/floor_plan.cc core/walls.cc core/world.cc core/render.cc core/sensors.cc core/simulator.cc
          core/bridge_options.cc core/tour.cc
  DEPS ralc_common_core ralc_grid_core box2d::box2d PNG::PNG nlohmann_json::nlohmann_json)
target_compile_definitions(ralc_sim_core PRIVATE RALC_SOURCE_PLANS_DIR="${CMAKE_SOURCE_DIR}/sim_bridge/plans")

ralc_add_library(ralc_sim_node
  SOURCES node/conversions.cc node/sim_node.cc
  DEPS ralc_sim_core ralc_runtime)
ralc_add_executable(ralc_sim_bridge SOURCES sim_bridge_main.cc DEPS ralc_sim_node)
ralc_add_executable(ralc_sim_probe SOURCES probe/sim_probe.cc probe/sim_probe_main.cc DEPS ralc_sim_core ralc_runtime)

if(RALC_BUILD_TESTS)
  ralc_add_test(sim_core_test
    SOURCES test/floor_plan_test.cc test/world_test.cc test/render_test.cc test/sensors_test.cc test/simulator_test.cc test/tour_test.cc
    DEPS ralc_sim_core ralc_test_support)
endif()
