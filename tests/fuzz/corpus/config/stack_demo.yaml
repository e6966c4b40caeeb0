# The first stack: two processes exchange checkable payloads over Fast DDS (localhost-only profile).
# Run: build/bin/ralc launch deploy/stacks/demo.yaml
name: demo
description: a talker and a listener exchanging 30 checked 4 KiB messages on demo/chatter
processes:
  - name: listener
    component: demo_listener
    config: ../config/demo_listener.yaml
    shutdown_on_exit: true      # the demo ends when the listener has everything
  - name: talker
    component: demo_talker
    config: ../config/demo_talker.yaml
    restart: {policy: on-failure, delay_s: 1.0, max_retries: 2}
