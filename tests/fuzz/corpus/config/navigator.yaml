# ralc_navigator: goals to velocity commands (components/navigator).
navigator:
  costmap:
    robot_radius_m: 0.17
    safety_margin_m: 0.08
    inflation_m: 0.4
    clearance_cost: 3.0
  max_speed_m_s: 0.3
  max_turn_rad_s: 0.8
  max_accel_m_s2: 0.5
  lookahead_m: 0.35
  rotate_in_place_rad: 0.7
  goal_tolerance_m: 0.2
  stop_distance_m: 0.25
  replan_period_s: 2.0
  stuck_timeout_s: 8.0
  stuck_progress_m: 0.1
  max_recoveries: 2
  goal_timeout_factor: 3.0
  heartbeat_timeout_s: 3.0
  align_heading: true           # at the goal, face the goal's heading (the frontier it was chosen for)
  heading_tolerance_rad: 0.3
  obstacle_memory_s: 60         # what blocked the robot stays in its costmap this long (0: off)
  teleop_timeout_s: 0.5         # `ralc teleop`: a velocity older than this (sim time) stops the robot
control_rate_hz: 20
status_period_s: 1.0
depth_mount: [0.12, 0.0, 0.0]
