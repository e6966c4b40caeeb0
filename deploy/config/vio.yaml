# ralc_vio: visual-inertial-wheel odometry (components/vio). The estimator's sensor model must match the
# robot: for the simulator these are sim_bridge's defaults (robot and sensors sections of sim_bridge.yaml).
estimator:
  first_keyframe_id: 0          # ralc explore --resume sets it past the checkpoint's ids
  wheel_radius_m: 0.035
  wheel_base_m: 0.23
  slip_sigma: 0.02
  gyro_noise_density: 0.004
  gyro_bias_random_walk: 0.00004
  gyro_initial_bias_sigma: 0.005
  gyro_scale_sigma: 0           # prior of the gyro's scale factor error, estimated online (0: off, the default; docs/slam.md)
  camera_mount: [0.1, 0.0, 0.0]
  range_sigma_base_m: 0.01
  range_sigma_prop: 0.02
  range_sigma_quad_per_m: 0.004
  bearing_sigma_rad: 0.005
  keyframe_distance_m: 0.3
  keyframe_angle_rad: 0.35
  # Depth scan matching (experimental: sensors/depth rows aligned to the keyframe's where VO has no
  # update, docs/slam.md): the depth camera's mount and range noise (sim_bridge's depth section).
  scan_matching: false
  depth_mount: [0.12, 0.0, 0.0]
  depth_sigma_base_m: 0.002
  depth_sigma_quad_per_m: 0.0025
  scan_covariance_scale: 1.0
max_input_wait_s: 0.5
odometry_csv: ""
ground_truth: false   # true: publish the simulator's ground truth (the reference map's localization)
state_file: ""        # the last keyframes, the encoders and the gyro bias and scale there, kept for a restart (docs/faults.md)
