# components/grid: the occupancy grid every core shares, its distance transform, and planning on it
# (costmap, A*, Dijkstra wavefront, line-of-sight shortening). No DDS.
ralc_add_core_library(ralc_grid_core
  SOURCES core/distance_transform.cc core/costmap.cc
  DEPS ralc_common_core)

if(RALC_BUILD_TESTS)
  ralc_add_test(grid_core_test
    SOURCES test/costmap_test.cc
    DEPS ralc_grid_core ralc_test_support)
endif()

# Message adapters the planning nodes share (the map as a grid, the robot's pose in the map frame).
ralc_add_library(ralc_map_inputs
  SOURCES node/map_inputs.cc
  DEPS ralc_grid_core ralc_pose_graph_core ralc_idl)
