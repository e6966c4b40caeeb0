# components/ros2_bridge: ralc's map, pose, scan, trajectory and goal also as ROS 2 standard messages on
# ROS 2 topic names (idl/ros2/ros2_msgs.idl, generated with fastddsgen -typeros2), for RViz2 and Nav2.
ralc_add_core_library(ralc_ros2_bridge_core SOURCES core/ros2_frames.cc DEPS ralc_common_core)

ralc_add_library(ralc_ros2_convert
  SOURCES node/ros2_convert.cc
  DEPS ralc_ros2_bridge_core ralc_pose_graph_core ralc_idl ralc_ros2_idl)

if(RALC_BUILD_TESTS)
  ralc_add_test(ros2_bridge_core_test
    SOURCES test/ros2_frames_test.cc test/ros2_convert_test.cc
    DEPS ralc_ros2_convert)
endif()

ralc_add_library(ralc_ros2_bridge_node
  SOURCES node/ros2_bridge_node.cc
  DEPS ralc_ros2_convert ralc_map_inputs ralc_runtime)
ralc_add_executable(ralc_ros2_bridge SOURCES ros2_bridge_main.cc DEPS ralc_ros2_bridge_node)
