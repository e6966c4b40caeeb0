# ralc_pgs_planner: the pose-graph-stabilizing hull tours (components/pgs_planner, docs/exploration.md).
tour:
  min_vertex_spacing_m: 1.0     # hull vertices closer than this to the previous kept one are merged
  max_vertices: 4               # at most this many (the least significant dropped); a closed-loop tour is 2n+1 waypoints
  closed_loops: true            # false: clockwise through the vertices and back the same way (2n-1 waypoints)
  slam_aware_return: false      # true: the return lap visits only the vertices where the first lap closed no loop (our extension)
  closure_radius_m: 1.0         # a loop closed this near a hull vertex counts for it
