# ralc_sim_bridge: the simulated home robot. `ralc_sim_bridge --print-config` lists every key.
plan: home                 # built-in (home, office) or a map_server .yaml / HouseExpo .json file
real_time_factor: 1.0      # free running: sim seconds per wall second (0: as fast as possible)
max_sim_time_s: 0          # stop at this sim time (0: never)
lockstep:
  enabled: false
  components: []
sim:
  seed: 1
  tick_s: 0.05
  substeps: 5
  cmd_timeout_s: 0.5
  dock: []                 # [x, y, yaw]; [] picks a free cell far from walls
  robot: {radius_m: 0.17, wheel_base_m: 0.23, wheel_radius_m: 0.035}
  depth: {rate_hz: 10, fov_deg: 87, rays: 88, min_range_m: 0.2, max_range_m: 4.0}
  wheels: {rate_hz: 50, ticks_per_revolution: 4096}
  imu: {rate_hz: 100}
  features: {rate_hz: 10, fov_deg: 90, max_range_m: 5.0}
