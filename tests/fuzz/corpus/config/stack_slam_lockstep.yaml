# The SLAM front and back end against the simulator in lockstep: sim_probe tours the home, vio makes
# odometry and keyframes, sensing the submaps, pose_graph closes loops and optimizes, mapper fuses the
# global map (add `--set export_stem=/tmp/home_map` to its args to save it for Nav2's map_server).
# Run: build/bin/ralc launch deploy/stacks/slam_lockstep.yaml
name: slam_lockstep
description: sim_bridge (home, lockstep), sim_probe touring for 200 s of sim time, vio, sensing, pose_graph, mapper
processes:
  - name: sim_probe
    component: sim_probe
    config: ../config/sim_probe.yaml
    args: ["--lockstep", "--set", "drive=tour", "--set", "tour_seed=3", "--set", "duration_s=200"]
    shutdown_on_exit: true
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
  - name: sim_bridge
    component: sim_bridge
    config: ../config/sim_bridge.lockstep.yaml
    args: ["--set", "sim.seed=3", "--set", "lockstep.components=[sim_probe, vio, sensing, pose_graph, mapper]"]
