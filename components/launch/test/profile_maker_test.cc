#include "components/launch/core/profile_maker.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "components/common/core/errors.h"
#include "tests/support/harness.h"

namespace ralc::launch {
namespace {

std::string Localhost() {
  std::ifstream in(ralc::testing::SourcePath("deploy/profiles/localhost.xml"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Qos(const std::string& xml) {
  const auto b = xml.find("    <data_writer ");
  const auto e = xml.rfind("</data_reader>");
  return b == std::string::npos || e == std::string::npos ? "" : xml.substr(b, e - b);
}

std::string ErrorOf(const ProfileRequest& r) {
  try {
    MakeProfile(r, Localhost());
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ProfileMaker, UnicastHasNoMulticastAndProbesThePeers) {
  ProfileRequest r;
  r.discovery = "unicast";
  r.address = "10.77.0.1";
  r.peers = {"10.77.0.2", "10.77.0.3"};
  const std::string xml = MakeProfile(r, Localhost());
  EXPECT_NE(xml.find("<interfaceWhiteList>\n          <address>10.77.0.1</address>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<metatrafficUnicastLocatorList>\n            <locator><udpv4><address>10.77.0.1</address>"),
            std::string::npos)
      << xml;
  // The peers, and this host's own address first (its processes find each other through it).
  const auto peers = xml.substr(xml.find("<initialPeersList>"));
  EXPECT_EQ(peers.find("<initialPeersList>\n            <locator><udpv4><address>10.77.0.1</address>"), 0u) << peers;
  EXPECT_NE(peers.find("<locator><udpv4><address>10.77.0.2</address></udpv4></locator>"), std::string::npos);
  EXPECT_NE(peers.find("<locator><udpv4><address>10.77.0.3</address></udpv4></locator>"), std::string::npos);
  // Given again as a peer, it is listed once.
  r.peers.push_back("10.77.0.1");
  const std::string again = MakeProfile(r, Localhost());
  const auto list = again.substr(again.find("<initialPeersList>"),
                                 again.find("</initialPeersList>") - again.find("<initialPeersList>"));
  EXPECT_EQ(list.find("10.77.0.1"), list.rfind("10.77.0.1")) << list;
  EXPECT_NE(xml.find("<transport_id>ralc_shm</transport_id>"), std::string::npos);
  EXPECT_EQ(xml.find("127.0.0.1"), std::string::npos) << "nothing of the localhost profile's transports";
  EXPECT_EQ(xml.find("discoveryProtocol"), std::string::npos);
  EXPECT_EQ(Qos(xml), Qos(Localhost()));
  EXPECT_FALSE(Qos(xml).empty());
}

TEST(ProfileMaker, ClientsNameTheServersGuidPrefixAndPort) {
  ProfileRequest r;
  r.discovery = "super-client";
  r.address = "192.168.1.30";
  r.servers = {"192.168.1.20", "192.168.1.21:11900"};
  r.server_id = 1;
  r.shared_memory = false;
  const std::string xml = MakeProfile(r, Localhost());
  EXPECT_NE(xml.find("<discoveryProtocol>SUPER_CLIENT</discoveryProtocol>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<RemoteServer prefix=\"44.53.01.5f.45.50.52.4f.53.49.4d.41\">"), std::string::npos);
  EXPECT_NE(xml.find("<RemoteServer prefix=\"44.53.02.5f.45.50.52.4f.53.49.4d.41\">"), std::string::npos);
  EXPECT_NE(xml.find("<address>192.168.1.20</address><port>11811</port>"), std::string::npos);
  EXPECT_NE(xml.find("<address>192.168.1.21</address><port>11900</port>"), std::string::npos);
  EXPECT_NE(xml.find("fast-discovery-server -i 1 -l 192.168.1.20 -p 11811"), std::string::npos);
  EXPECT_EQ(xml.find("ralc_shm"), std::string::npos) << "--no-shared-memory";
  r.discovery = "client";
  EXPECT_NE(MakeProfile(r, Localhost()).find("<discoveryProtocol>CLIENT</discoveryProtocol>"), std::string::npos);
  r.discovery = "multicast";
  const std::string multicast = MakeProfile(r, Localhost());
  EXPECT_EQ(multicast.find("discoveryProtocol"), std::string::npos);
  EXPECT_EQ(multicast.find("initialPeersList"), std::string::npos);
  EXPECT_EQ(multicast.find("metatrafficUnicastLocatorList"), std::string::npos);
}

TEST(ProfileMaker, BadRequestsNameTheOption) {
  ProfileRequest r;
  r.discovery = "broadcast";
  r.address = "10.0.0.1";
  EXPECT_NE(ErrorOf(r).find("key '--discovery': 'broadcast': expected multicast, unicast, client or super-client"),
            std::string::npos);
  r.discovery = "unicast";
  EXPECT_NE(ErrorOf(r).find("key '--peer': unicast discovery needs"), std::string::npos);
  r.peers = {"10.0.0.300"};
  EXPECT_NE(ErrorOf(r).find("'10.0.0.300' is not an IPv4 address"), std::string::npos);
  r.peers = {"10.0.0.2"};
  r.address = "127.0.0.1";
  EXPECT_NE(ErrorOf(r).find("loopback"), std::string::npos);
  r.address = "";
  EXPECT_NE(ErrorOf(r).find("key '--address': missing"), std::string::npos);
  r.address = "10.0.0.1";
  r.discovery = "client";
  EXPECT_NE(ErrorOf(r).find("key '--server': client discovery needs the discovery server"), std::string::npos);
  r.servers = {"10.0.0.5:99999"};
  EXPECT_NE(ErrorOf(r).find("expected ADDRESS[:PORT] with a port in 1..65535"), std::string::npos);
  r.servers = {"10.0.0.5:80x"};
  EXPECT_NE(ErrorOf(r).find("expected ADDRESS[:PORT]"), std::string::npos);
  EXPECT_NE(
      [&] {
        try {
          MakeProfile(ProfileRequest{"multicast", "10.0.0.1", {}, {}, 0, true}, "<dds/>");
        } catch (const common::InputError& e) {
          return std::string(e.what());
        }
        return std::string("no error");
      }()
          .find("no data_writer/data_reader QoS profiles"),
      std::string::npos);
}

}  // namespace
}  // namespace ralc::launch
