# ralc_sim_bridge in lockstep with the probe: reproducible from the seed, as fast as the slowest component.
plan: home
lockstep:
  enabled: true
  components: [sim_probe]
sim:
  seed: 7
