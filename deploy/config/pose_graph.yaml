# ralc_pose_graph: keyframes into the pose graph, loop closures, optimization (components/pose_graph).
backend:
  loop_closure:
    min_separation: 15            # keyframes between a candidate and the new one
    view_overlap_m: 2.5           # candidates whose cameras may have seen the same landmarks
    gate_sigmas: 3.0
    max_candidates: 3
    unmodelled_sigma_m: 0.4       # added to each candidate's predicted sigma: slips and bumps the odometry
    unmodelled_sigma_rad: 0.04    # covariance does not model (docs/slam.md)
    max_accepted: 3               # closures added per keyframe, the most precise first
    marginalized_candidates: false # match marginalized keyframes too, a closure tying their anchor
    attachment_sigma_m: 0.08      # the error of a marginalized keyframe's pose frozen on its anchor
    attachment_sigma_rad: 0.04
    heading_weight_m_per_rad: 1.0  # candidates ranked by distance + this * heading difference
    match_gate_m: 0.3
    ransac_iterations: 300
    inlier_sigmas: 3.0
    min_inliers: 8
    max_rms_sigmas: 1.5
    max_sigma_m: 0.10             # weak closures are refused
    max_sigma_rad: 0.05
    max_sigma_unconfirmed_m: 0.10 # ... of a closure the depth rows do not confirm (0.10: off; docs/slam.md)
    consistency_chi2: 16.27
    information_scale: 0.5
    cauchy_width: 1.0
    camera_mount: [0.1, 0.0, 0.0] # as vio's
    range_sigma_base_m: 0.01
    range_sigma_prop: 0.02
    range_sigma_quad_per_m: 0.004
    bearing_sigma_rad: 0.005
    scan_refinement:              # verified closures refined by the two keyframes' depth rows (ICP)
      enabled: true
      depth_mount: [0.12, 0.0, 0.0]  # the depth camera and its noise, as the sensor's
      depth_sigma_base_m: 0.002
      depth_sigma_quad_per_m: 0.0025
      min_pairs: 30
      max_rms_m: 0.03
      gate_m: 0.15                # first association gate around the features' relative pose
      covariance_scale: 4.0       # on the ICP covariance (correlated point errors)
      consistency_chi2: 16.27     # rows against features (3 dof); beyond it the features alone count
  optimizer:
    max_iterations: 500
    function_tolerance: 1.0e-5
    gradient_tolerance: 1.0e-12
    parameter_tolerance: 1.0e-8
    initial_trust_region_radius: 1.0e9
    num_threads: 1
  optimize_every: 10
  dock_views_radius_m: 0.5      # after a recovery's restore, the dock's marginalized keyframes (this near
  relocalize_keyframes: 30      # the first) are loop-closure candidates for this many keyframes, until
                                # one closes with them and relocalizes the robot (0: off)
publish_period_s: 1.0
graph_out: ""
keyframes_csv: ""
outputs_period_s: 5.0
state_file: ""               # the whole graph, kept for a restart (docs/faults.md)
state_period_s: 5.0          # ... rewritten this often (component time) when it changed, and after each marginalization
