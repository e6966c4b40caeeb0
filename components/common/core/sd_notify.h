#pragma once

// The systemd notify protocol (sd_notify(3)) without libsystemd: a datagram with "READY=1",
// "WATCHDOG=1", "STOPPING=1" or "STATUS=..." to the unix socket $NOTIFY_SOCKET names (a path, or an
// abstract socket when it starts with '@'). Components send READY=1 when active and WATCHDOG=1 with each
// heartbeat, so a unit with Type=notify and WatchdogSec= restarts a component whose heartbeat stopped
// (deploy/systemd, docs/deploy.md).

#include <string>

namespace ralc::common {

// True when $NOTIFY_SOCKET is set (the process runs under a systemd unit with Type=notify, or a test).
bool SdNotifyEnabled();
// Sends `state` ("READY=1", "WATCHDOG=1", ...). False, and nothing sent, without $NOTIFY_SOCKET or when
// the socket refuses it (systemd gone: never an error for the component).
bool SdNotify(const std::string& state);

}  // namespace ralc::common
