# ralc_frontier_planner: frontiers of the global map and their cost (components/frontier_planner).
planner:
  costmap:
    robot_radius_m: 0.17
    safety_margin_m: 0.08       # lethal closer than radius + margin to an occupied cell
    inflation_m: 0.4            # extra path cost decays to 0 over this beyond the lethal distance
    clearance_cost: 3.0
  beta_angle: 0.5               # beta_1: metres of path per radian of turn
  beta_switch: 1.0              # beta_3: metres of path a change of target costs
  beta_gain: 0.02               # beta_4: metres of path per frontier cell
  min_frontier_cells: 6
  max_cluster_extent_m: 2.0
  reach_radius_m: 1.0           # targets: a reachable cell within this of the frontier
  same_target_m: 0.6
  blacklist_radius_m: 0.6
  unreachable_cycles: 3
  max_pocket_m2: 1.0            # enclosed pockets of unknown smaller than this make no frontier (furniture)
  target_persistence_cycles: 3  # the previous target is kept while its frontier is missing this many cycles
  max_failures: 3               # a blacklisted place is retried when nothing else is left, until this
reached_settle_s: 3.0           # a reached target proposed again this long after is blacklisted for good
