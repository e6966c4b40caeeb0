# ralc_sim_probe: drives the robot with a scripted command and records the ground truth.
drive: weave
command_rate_hz: 20
duration_s: 30
trajectory_csv: ""
