# The simulator in lockstep with the scripted driver, the odometry and the submaps: slam/odometry,
# slam/keyframe and mapping/submap from the simulated sensors.
# Run: build/bin/ralc launch deploy/stacks/vio_lockstep.yaml
name: vio_lockstep
description: sim_bridge (home plan, lockstep), sim_probe driving for 30 s of sim time, vio, sensing
processes:
  - name: sim_probe
    component: sim_probe
    config: ../config/sim_probe.yaml
    args: ["--lockstep"]
    shutdown_on_exit: true
  - name: vio
    component: vio
    config: ../config/vio.yaml
    args: ["--lockstep"]
  - name: sensing
    component: sensing
    config: ../config/sensing.yaml
    args: ["--lockstep"]
  - name: sim_bridge
    component: sim_bridge
    config: ../config/sim_bridge.lockstep.yaml
    args: ["--set", "lockstep.components=[sim_probe, vio, sensing]"]
