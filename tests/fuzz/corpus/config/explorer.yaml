# ralc_explorer: the exploration flow chart (components/explorer).
explorer:
  method: frontier              # frontier | ralc | ralc-nomarg | alcv2 (`ralc explore --method` sets it)
  cycle_period_s: 1.0           # planning cycle, sim time
  no_frontier_cycles: 3         # cycles without a reachable frontier before returning to the dock
  same_target_m: 0.6
  goal_tolerance_m: 0.35
  dock_tolerance_m: 0.25
  max_consecutive_failures: 10
  dock_attempts: 3
  start_timeout_s: 30
  look_around_steps: 4          # one turn on the spot at the dock, at the start and after the return (0: none)
  alc_tolerance_m: 0.3          # ALC targets
  pgs_tolerance_m: 0.35         # PGS hull vertices
  planner_timeout_cycles: 10    # without a fresh ALC/PGS proposal this long, that planner is taken as absent
  region_timeout_cycles: 15     # between regions without the region manager opening one: failed
  recovery_after_failures: 3    # places been to (hull vertices, ALC targets, no-path goals) unreachable in a row: recover (0: off)
  max_recoveries: 2             # more failures than this: the exploration fails
  recovery_timeout_cycles: 60   # waiting for the checkpoint's restore
  return_wait_cycles: 3         # given to a return by hand before the restore (the teleport takes one)
  resume: false                 # start by restoring the latest checkpoint (ralc explore --resume sets it)
exit_when_done: true            # end the process (and a stack with shutdown_on_exit) when done
report_json: ""
return_by: teleport             # teleport (the simulator's sim/teleport) | operator (a warning asks to carry it)
