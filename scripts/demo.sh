#!/usr/bin/env bash
# The main job: installs the dependencies if missing, builds, and runs
#   1. the demo stack: two components exchanging checked messages over Fast DDS (this host only);
#   2. the simulator stack: the simulated robot in the built-in home, driven in lockstep for 30 s of sim
#      time (same seed, same trajectory);
#   3. the SLAM stack: the robot tours the home for 200 s of sim time while vio, sensing and pose_graph
#      build odometry, submaps and a loop-closed pose graph (each process prints its statistics);
#   4. a whole exploration of the built-in home with the R-ALC method (`ralc explore`: regions, active
#      loop closure, hull tours, marginalization, a checkpoint per region; about 5 minutes on 2 cores),
#      into ./explore_home. RALC_METHOD=frontier makes it the plain frontier exploration (about 75 s).
# Extra arguments go to every `ralc launch` call.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh"
build="${RALC_BUILD_DIR:-$root/build}"
"$build/bin/ralc" launch "$root/deploy/stacks/demo.yaml" --max-runtime 120 "$@"
"$build/bin/ralc" launch "$root/deploy/stacks/sim_lockstep.yaml" --max-runtime 120 "$@"
"$build/bin/ralc" launch "$root/deploy/stacks/slam_lockstep.yaml" --max-runtime 300 "$@"
exec "$build/bin/ralc" explore --plan home --method "${RALC_METHOD:-ralc}" --lockstep --out "${RALC_EXPLORE_OUT:-explore_home}"
