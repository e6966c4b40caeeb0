# R-ALC exploration of the home split across a robot and a laptop (docs/deploy.md): the simulator (on a
# real robot: the drivers), sensing, vio, pose_graph and navigator run on the robot; mapper, planners,
# explorer, checkpointer and the live view on the laptop. The same processes as ralc_lockstep.yaml.
#   robot:  ralc launch deploy/stacks/ralc_robot_laptop.yaml --host robot  --profile ROBOT.xml
#   laptop: ralc launch deploy/stacks/ralc_robot_laptop.yaml --host laptop --profile LAPTOP.xml
#   one machine, every process: ralc launch deploy/stacks/ralc_robot_laptop.yaml --host all
# The explorer (laptop) ends the laptop's launch when the exploration is over, and the robot's launch
# follows when it sees the explorer's last heartbeat. Lockstep runs over the network as well (the clock is
# the simulator's sim/clock; docs/deploy.md "Clock").
name: ralc_robot_laptop
description: R-ALC exploration of the home, robot + laptop (lockstep)
hosts:
  - name: robot
    description: simulator (or drivers), sensing, VIO, pose graph, navigator
  - name: laptop
    description: mapper, planners, explorer, checkpointer, live view
processes:
  - name: vio
    host: robot
    component: vio
    config: ../config/vio.yaml
    args: ["--lockstep"]
  - name: sensing
    host: robot
    component: sensing
    config: ../config/sensing.yaml
    args: ["--lockstep"]
  - name: pose_graph
    host: robot
    component: pose_graph
    config: ../config/pose_graph.yaml
    args: ["--lockstep"]
  - name: mapper
    host: laptop
    component: mapper
    config: ../config/mapper.yaml
    args: ["--lockstep"]
  - name: frontier_planner
    host: laptop
    component: frontier_planner
    config: ../config/frontier_planner.yaml
    args: ["--lockstep"]
  - name: region_manager
    host: laptop
    component: region_manager
    config: ../config/region_manager.yaml
    args: ["--lockstep"]
  - name: alc_planner
    host: laptop
    component: alc_planner
    config: ../config/alc_planner.yaml
    args: ["--lockstep"]
  - name: pgs_planner
    host: laptop
    component: pgs_planner
    config: ../config/pgs_planner.yaml
    args: ["--lockstep"]
  - name: navigator
    host: robot
    component: navigator
    config: ../config/navigator.yaml
    args: ["--lockstep"]
  - name: explorer
    host: laptop
    component: explorer
    config: ../config/explorer.yaml
    args: ["--lockstep", "--set", "explorer.method=ralc"]
    shutdown_on_exit: true
  - name: checkpointer
    host: laptop
    component: checkpointer
    config: ../config/checkpointer.yaml
  - name: view
    host: laptop
    executable: ralc
    args: ["view", "--port", "8765"]
    required: false
  - name: sim_bridge
    host: robot
    component: sim_bridge
    config: ../config/sim_bridge.lockstep.yaml
    args: ["--set", "sim.seed=1", "--set", "max_sim_time_s=5400",
           "--set", "lockstep.components=[vio, sensing, pose_graph, mapper, frontier_planner, region_manager, alc_planner, pgs_planner, navigator, explorer]"]
