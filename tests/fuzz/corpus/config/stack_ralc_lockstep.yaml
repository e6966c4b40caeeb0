# R-ALC exploration of the home, every box its own process, in lockstep with the simulator: the frontier
# stack (explore_lockstep.yaml) plus region_manager, alc_planner and pgs_planner, the explorer in method
# ralc (docs/exploration.md). The explorer ends the stack after the global stabilization and the return.
# `ralc explore --method ralc` runs the same with the run files of docs/evaluation.md and scores it.
# Run: build/bin/ralc launch deploy/stacks/ralc_lockstep.yaml
name: ralc_lockstep
description: R-ALC exploration of the home (lockstep)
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
  - name: region_manager
    component: region_manager
    config: ../config/region_manager.yaml
    args: ["--lockstep"]
  - name: alc_planner
    component: alc_planner
    config: ../config/alc_planner.yaml
    args: ["--lockstep"]
  - name: pgs_planner
    component: pgs_planner
    config: ../config/pgs_planner.yaml
    args: ["--lockstep"]
  - name: navigator
    component: navigator
    config: ../config/navigator.yaml
    args: ["--lockstep"]
  - name: explorer
    component: explorer
    config: ../config/explorer.yaml
    args: ["--lockstep", "--set", "explorer.method=ralc"]
    shutdown_on_exit: true
  - name: sim_bridge
    component: sim_bridge
    config: ../config/sim_bridge.lockstep.yaml
    args: ["--set", "sim.seed=1", "--set", "max_sim_time_s=5400",
           "--set", "lockstep.components=[vio, sensing, pose_graph, mapper, frontier_planner, region_manager, alc_planner, pgs_planner, navigator, explorer]"]
