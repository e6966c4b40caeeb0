# The simulator in lockstep with a scripted driver: the same seed gives the same trajectory, bit for bit.
# Run: build/bin/ralc launch deploy/stacks/sim_lockstep.yaml
name: sim_lockstep
description: sim_bridge (home plan, lockstep) driven by sim_probe for 30 s of sim time
processes:
  - name: sim_probe
    component: sim_probe
    config: ../config/sim_probe.yaml
    args: ["--lockstep"]
    shutdown_on_exit: true
  - name: sim_bridge
    component: sim_bridge
    config: ../config/sim_bridge.lockstep.yaml
