#include "components/launch/core/profile_maker.h"

#include <arpa/inet.h>

#include <sstream>

#include "components/common/core/errors.h"

namespace ralc::launch {

using common::InputError;

namespace {

void CheckAddress(const std::string& address, const std::string& option) {
  in_addr a{};
  if (address.empty()) throw InputError("", option, "missing (an IPv4 address, e.g. 192.168.1.20)");
  if (inet_pton(AF_INET, address.c_str(), &a) != 1) {
    throw InputError("", option, "'" + address + "' is not an IPv4 address");
  }
  if ((ntohl(a.s_addr) >> 24) == 127) {
    throw InputError("", option, address + " is a loopback address: the localhost profile is for one host");
  }
}

// The GUID prefix fast-discovery-server gives server ID: 44.53.<ID>.5f.45.50.52.4f.53.49.4d.41.
std::string ServerPrefix(int id) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "44.53.%02x.5f.45.50.52.4f.53.49.4d.41", id);
  return buf;
}

std::string Locator(const std::string& address, int port = 0) {
  std::string s = "<locator><udpv4><address>" + address + "</address>";
  if (port > 0) s += "<port>" + std::to_string(port) + "</port>";
  return s + "</udpv4></locator>";
}

}  // namespace

std::string MakeProfile(const ProfileRequest& r, const std::string& localhost_xml) {
  const bool simple = r.discovery == "multicast" || r.discovery == "unicast";
  const bool client = r.discovery == "client" || r.discovery == "super-client";
  if (!simple && !client) {
    throw InputError("", "--discovery", "'" + r.discovery + "': expected multicast, unicast, client or super-client");
  }
  CheckAddress(r.address, "--address");
  if (r.discovery == "unicast" && r.peers.empty()) {
    throw InputError("", "--peer", "unicast discovery needs the other hosts' addresses (--peer ADDRESS, repeated)");
  }
  for (const auto& p : r.peers) CheckAddress(p, "--peer");
  if (client && r.servers.empty()) {
    throw InputError("", "--server", r.discovery + " discovery needs the discovery server (--server ADDRESS[:PORT])");
  }
  std::vector<std::pair<std::string, int>> servers;
  for (const auto& s : r.servers) {
    const auto colon = s.find(':');
    const std::string address = s.substr(0, colon);
    int port = 11811;
    if (colon != std::string::npos) {
      try {
        std::size_t used = 0;
        port = std::stoi(s.substr(colon + 1), &used);
        if (used != s.size() - colon - 1 || port <= 0 || port > 65535) throw std::out_of_range("port");
      } catch (const std::exception&) {
        throw InputError("", "--server", "'" + s + "': expected ADDRESS[:PORT] with a port in 1..65535");
      }
    }
    CheckAddress(address, "--server");
    servers.emplace_back(address, port);
  }
  if (r.server_id < 0 || r.server_id + static_cast<int>(servers.size()) > 256) {
    throw InputError("", "--server-id", "out of range 0..255");
  }
  const auto qos_begin = localhost_xml.find("    <data_writer ");
  const auto qos_end = localhost_xml.rfind("</data_reader>");
  if (qos_begin == std::string::npos || qos_end == std::string::npos || qos_end < qos_begin) {
    throw InputError("", "localhost profile", "has no data_writer/data_reader QoS profiles to copy");
  }
  const std::string qos = localhost_xml.substr(qos_begin, qos_end + 14 - qos_begin);

  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!--\n  Written by `ralc profile make --discovery " << r.discovery << " --address " << r.address;
  for (const auto& p : r.peers) x << " --peer " << p;
  for (const auto& s : r.servers) x << " --server " << s;
  if (client && r.server_id != 0) x << " --server-id " << r.server_id;
  if (!r.shared_memory) x << " --no-shared-memory";
  x << "` (docs/deploy.md).\n";
  if (r.discovery == "multicast") {
    x << "  Discovery: multicast 239.255.0.1 on the interface of " << r.address << " only.\n";
  } else if (r.discovery == "unicast") {
    x << "  Discovery: unicast only (no multicast at all) to this host and the peers, participant ids 0..31 on "
         "each.\n";
  } else {
    x << "  Discovery: through the discovery server(s); run one with\n"
      << "    fast-discovery-server -i " << r.server_id << " -l " << servers.front().first << " -p "
      << servers.front().second << "\n";
  }
  x << "  UDP on " << r.address << " only"
    << (r.shared_memory ? "; processes of this host exchange data through shared memory" : "") << ".\n"
    << "  The QoS profiles are the localhost profile's.\n-->\n"
    << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n  <profiles>\n"
    << "    <transport_descriptors>\n";
  if (r.shared_memory) {
    x << "      <transport_descriptor>\n        <transport_id>ralc_shm</transport_id>\n        <type>SHM</type>\n"
      << "        <segment_size>4194304</segment_size>\n      </transport_descriptor>\n";
  }
  x << "      <transport_descriptor>\n        <transport_id>ralc_udp</transport_id>\n        <type>UDPv4</type>\n"
    << "        <sendBufferSize>4194304</sendBufferSize>\n        <receiveBufferSize>4194304</receiveBufferSize>\n"
    << "        <maxInitialPeersRange>32</maxInitialPeersRange>\n"
    << "        <interfaceWhiteList>\n          <address>" << r.address << "</address>\n"
    << "        </interfaceWhiteList>\n      </transport_descriptor>\n    </transport_descriptors>\n\n"
    << "    <participant profile_name=\"ralc_participant\" is_default_profile=\"true\">\n      <rtps>\n"
    << "        <useBuiltinTransports>false</useBuiltinTransports>\n        <userTransports>\n";
  if (r.shared_memory) x << "          <transport_id>ralc_shm</transport_id>\n";
  x << "          <transport_id>ralc_udp</transport_id>\n        </userTransports>\n"
    << "        <sendSocketBufferSize>4194304</sendSocketBufferSize>\n"
    << "        <listenSocketBufferSize>4194304</listenSocketBufferSize>\n        <builtin>\n";
  if (r.discovery == "unicast") {
    // A metatraffic unicast locator of our own: no default multicast locator is created (port 0: the
    // well-known port of the participant id).
    x << "          <metatrafficUnicastLocatorList>\n            " << Locator(r.address)
      << "\n          </metatrafficUnicastLocatorList>\n          <initialPeersList>\n";
    // This host's own address first: with no multicast, the processes of one host find each other only
    // by announcing themselves to it.
    x << "            " << Locator(r.address) << "\n";
    for (const auto& p : r.peers) {
      if (p != r.address) x << "            " << Locator(p) << "\n";
    }
    x << "          </initialPeersList>\n";
  } else if (client) {
    x << "          <discovery_config>\n            <discoveryProtocol>"
      << (r.discovery == "client" ? "CLIENT" : "SUPER_CLIENT") << "</discoveryProtocol>\n"
      << "            <discoveryServersList>\n";
    for (std::size_t i = 0; i < servers.size(); ++i) {
      x << "              <RemoteServer prefix=\"" << ServerPrefix(r.server_id + static_cast<int>(i)) << "\">\n"
        << "                <metatrafficUnicastLocatorList>\n                  "
        << Locator(servers[i].first, servers[i].second) << "\n"
        << "                </metatrafficUnicastLocatorList>\n              </RemoteServer>\n";
    }
    x << "            </discoveryServersList>\n          </discovery_config>\n";
  }
  x << "        </builtin>\n      </rtps>\n    </participant>\n\n" << qos << "\n  </profiles>\n</dds>\n";
  return x.str();
}

}  // namespace ralc::launch
