#pragma once

// `ralc profile make`: writes a multi-host Fast DDS profile (docs/deploy.md) — this host's transports and
// discovery — with the project's QoS profiles copied from the localhost profile, so that every profile
// file defines the same data_writer/data_reader profiles (topics.h names them).

#include <string>
#include <vector>

namespace ralc::launch {

struct ProfileRequest {
  // multicast: SIMPLE discovery by multicast on the interface of `address` only.
  // unicast: no multicast at all; discovery by unicast to `peers` (the Wi-Fi without multicast case).
  // client / super-client: discovery through the discovery servers `servers` (fast-discovery-server);
  // a super-client (monitoring tools) learns every endpoint the server knows, a client only its matches.
  std::string discovery;
  std::string address;               // this host's IPv4 address on the robot-laptop network
  std::vector<std::string> peers;    // unicast: the other hosts' addresses
  std::vector<std::string> servers;  // client, super-client: ADDRESS[:PORT] (port 11811)
  int server_id = 0;                 // fast-discovery-server -i ID of the first server (then ID+1, ...)
  bool shared_memory = true;         // processes of this host still talk through shared memory
};

// The profile XML. `localhost_xml` is the text of the localhost profile, whose QoS profiles are copied.
// InputError naming the option for a bad request (unknown discovery, a missing or malformed address, no
// peers for unicast, no servers for a client).
std::string MakeProfile(const ProfileRequest& request, const std::string& localhost_xml);

}  // namespace ralc::launch
