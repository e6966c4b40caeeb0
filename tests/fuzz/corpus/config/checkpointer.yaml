# ralc_checkpointer: per-region checkpoints (components/checkpointer, docs/checkpoints.md).
dir: checkpoints              # where the checkpoint files go (ralc explore: DIR/checkpoints)
retention: 0                  # checkpoints that verify kept (0: all)
timeout_s: 30.0               # wall time to wait for every component's section or confirmation
components: [pose_graph, mapper, region_manager, explorer]
plan: ""                      # written into each header
