# ralc_ros2_bridge: ralc's map, pose, scan, trajectory and goal as ROS 2 standard messages on ROS 2 topic
# names, for RViz2 / Nav2 on the same domain (components/ros2_bridge, docs/ros2.md).
namespace: ""                    # "" : rt/map, rt/tf, ...; "robot1": rt/robot1/map, ...
map_frame: map
odom_frame: odom
base_frame: base_link
scan_frame: depth_camera
depth_mount: [0.12, 0.0, 0.0]    # base_link -> depth_camera, as sensing's
tf_rate_hz: 20.0                 # odom -> base_link and rt/robot_pose at most this often
scan_time_s: 0.1                 # the depth camera's period
clock: true                      # rt/clock from sim/clock (ROS 2 nodes with use_sim_time)
