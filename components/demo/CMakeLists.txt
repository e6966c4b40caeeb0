# Demo components: the first stack (deploy/stacks/demo.yaml) and the multi-process tests use them.
ralc_add_library(ralc_demo_nodes SOURCES demo_nodes.cc DEPS ralc_runtime)
ralc_add_executable(ralc_demo_talker SOURCES demo_talker_main.cc DEPS ralc_demo_nodes)
ralc_add_executable(ralc_demo_listener SOURCES demo_listener_main.cc DEPS ralc_demo_nodes)
