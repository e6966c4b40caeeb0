# ralc_alc_planner: active loop closure (components/alc_planner, docs/exploration.md).
candidates:
  min_features: 20              # a keyframe this rich in features seeds or joins a candidate
  cluster_radius_m: 1.0
  cluster_heading_rad: 0.8
  min_keyframes: 3              # keyframes a candidate groups at least
target:
  du_threshold: 20.0            # Delta U = det S / det R at the target above which ALC is active
  distance_weight: 0.2          # reward lost per metre of A* travel
  richness_weight: 0.5          # reward per log(mean feature count)
  min_distance_m: 1.0           # candidates nearer than this are where the robot is
closure_sigma_m: 0.05           # R: expected closure noise (translation, per axis)
closure_sigma_rad: 0.03         # R: rotation
restrict_to_region: true        # R-ALC: candidates inside the explorer's region only (false: ALCv2 mode)
tried_radius_m: 1.0             # candidates near one the robot was sent to are not proposed again
costmap:
  robot_radius_m: 0.17
  safety_margin_m: 0.08
  inflation_m: 0.4
  clearance_cost: 3.0
