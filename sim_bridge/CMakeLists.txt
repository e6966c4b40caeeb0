# The simulator (issue 3) lands here: core/ (Box2D world, sensors), node/, sim_bridge_main.cc.
