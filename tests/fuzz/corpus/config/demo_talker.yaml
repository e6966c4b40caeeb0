# ralc_demo_talker: publishes checkable payloads on demo/chatter.
# Every key is optional; `ralc_demo_talker --print-config` lists all of them with their defaults.
rate_hz: 10.0
samples: 30
payload_bytes: 4096
wait_for_listeners: 1
