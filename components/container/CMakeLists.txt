# components/container: ralc_container, the processes of a stack as nodes of one process (composed mode).
ralc_add_executable(ralc_container
  SOURCES container_main.cc
  DEPS ralc_launch_core ralc_sim_node ralc_vio_node ralc_sensing_node ralc_pose_graph_node ralc_mapper_node
       ralc_frontier_planner_node ralc_navigator_node ralc_explorer_node ralc_region_manager_node
       ralc_alc_planner_node ralc_pgs_planner_node ralc_checkpointer_node)
