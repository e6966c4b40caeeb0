# ralc_demo_listener: verifies and counts the payloads on demo/chatter.
expect: 30
timeout_s: 30.0
print_every: 5
