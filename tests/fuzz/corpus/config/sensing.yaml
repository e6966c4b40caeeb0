# ralc_sensing: per-keyframe local submaps (components/sensing).
submaps:
  first_submap_id: 0            # ralc explore --resume sets it past the checkpoint's ids
  resolution_m: 0.05            # as in the paper
  keyframes_per_submap: 5       # a new submap every 5 keyframes ...
  submap_distance_m: 1.5        # ... or 1.5 m from the current submap's origin
  max_range_m: 4.0              # the depth camera's range: rays without return are free up to here
  prob_hit: 0.7
  prob_miss: 0.4
  clamp_min: 0.12
  clamp_max: 0.97
  depth_mount: [0.12, 0.0, 0.0] # as sim_bridge's depth camera
  max_odometry_gap_s: 0.5
  footprint_radius_m: 0.17      # the robot's disc is free at every scan (0: off)
publish_period_s: 1.0
