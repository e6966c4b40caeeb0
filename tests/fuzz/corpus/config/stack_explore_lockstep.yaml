# Plain frontier exploration of the home, every box its own process, in lockstep with the simulator:
# sim_bridge -> vio, sensing -> pose_graph -> mapper -> frontier_planner -> explorer -> navigator -> sim.
# The explorer ends the stack when no reachable frontier is left and the robot is back at its dock.
# `ralc explore` runs this stack with the run files of docs/evaluation.md and scores it.
# Run: build/bin/ralc launch deploy/stacks/explore_lockstep.yaml
name: explore_lockstep
description: frontier exploration of the home (lockstep)
processes:
  - name: vio
    component: vio
    config: ../config/vio.yaml
    args: ["--lockstep"]
  - name: sensing
    component: sensing
    config: ../config/sensing.yaml
    args: ["--lockstep"]
  - name: pose_graph
    component: pose_graph
    config: ../config/pose_graph.yaml
    args: ["--lockstep"]
  - name: mapper
    component: mapper
    config: ../config/mapper.yaml
    args: ["--lockstep"]
  - name: frontier_planner
    component: frontier_planner
    config: ../config/frontier_planner.yaml
    args: ["--lockstep"]
  - name: navigator
    component: navigator
    config: ../config/navigator.yaml
    args: ["--lockstep"]
  - name: explorer
    component: explorer
    config: ../config/explorer.yaml
    args: ["--lockstep"]
    shutdown_on_exit: true
  - name: sim_bridge
    component: sim_bridge
    config: ../config/sim_bridge.lockstep.yaml
    args: ["--set", "sim.seed=1", "--set", "max_sim_time_s=1800",
           "--set", "lockstep.components=[vio, sensing, pose_graph, mapper, frontier_planner, navigator, explorer]"]
