# sim_bridge: the Box2D world every other component is tested against.
find_package(box2d 2.4 REQUIRED)
find_package(PNG REQUIRED)

ralc_add_core_library(ralc_sim_core
  SOURCES core/floor_plan.cc core/walls.cc core/world.cc core/render.cc core/sensors.cc core/simulator.cc
  DEPS ralc_common_core box2d::box2d PNG::PNG nlohmann_json::nlohmann_json)

if(RALC_BUILD_TESTS)
  ralc_add_test(sim_core_test
    SOURCES test/floor_plan_test.cc test/world_test.cc test/render_test.cc test/sensors_test.cc test/simulator_test.cc
    DEPS ralc_sim_core ralc_test_support)
endif()
