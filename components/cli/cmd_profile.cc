#include <fstream>
#include <iostream>
#include <sstream>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/common/core/files.h"
#include "components/common/dds/participant.h"
#include "components/launch/core/profile_maker.h"

namespace ralc::cli {

void AddProfileCommand(CLI::App& parent, int& exit_code) {
  auto* profile = parent.add_subcommand("profile", "Fast DDS XML profiles");
  profile->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  auto* check = profile->add_subcommand(
      "check", "Check that a profile file parses and defines the ralc participant and every QoS profile");
  check->add_option("file", *file, "XML profile file")->required();
  check->callback([file, &exit_code] {
    try {
      dds::LoadProfiles(*file);
      const auto missing = dds::MissingQosProfiles();
      if (!missing.empty()) {
        std::string list;
        for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
        throw common::InputError(*file, "", "missing QoS profiles: " + list);
      }
      std::cout << *file << ": ok (participant profile " << dds::kParticipantProfile << " and all QoS profiles)\n";
      exit_code = common::kExitOk;
    } catch (const common::InputError& e) {
      std::cerr << "ralc profile check: error: " << e.what() << std::endl;
      exit_code = common::kExitBadInput;
    }
  });

  auto request = std::make_shared<launch::ProfileRequest>();
  auto out = std::make_shared<std::string>();
  auto* make = profile->add_subcommand(
      "make", "Write a multi-host profile (multicast on one interface, unicast peers, discovery-server client)");
  make->add_option("--discovery", request->discovery, "multicast | unicast | client | super-client")->required();
  make->add_option("--address", request->address, "This host's IPv4 address on the robot-laptop network")->required();
  make->add_option("--peer", request->peers, "unicast: another host's address (repeat for each)");
  make->add_option("--server", request->servers, "client, super-client: a discovery server ADDRESS[:PORT]");
  make->add_option("--server-id", request->server_id, "fast-discovery-server -i of the first server (default 0)");
  auto no_shm = std::make_shared<bool>(false);
  make->add_flag("--no-shared-memory", *no_shm, "UDP only, also between the processes of this host");
  make->add_option("-o,--output", *out, "Write here (default: print)");
  make->callback([request, out, no_shm, &exit_code] {
    try {
      request->shared_memory = !*no_shm;
      const std::string template_path = dds::DefaultProfileFile();
      std::ifstream in(template_path);
      std::stringstream text;
      text << in.rdbuf();
      const std::string xml = launch::MakeProfile(*request, text.str());
      if (out->empty()) {
        std::cout << xml;
      } else {
        common::ReplaceFile(*out, xml);
        dds::LoadProfiles(*out);  // it must load like any profile
        std::cerr << "wrote " << *out << " (check: ralc profile check " << *out << ")\n";
      }
      exit_code = common::kExitOk;
    } catch (const common::InputError& e) {
      std::cerr << "ralc profile make: error: " << e.what() << std::endl;
      exit_code = common::kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "ralc profile make: " << e.what() << std::endl;
      exit_code = common::kExitFailure;
    }
  });
}

}  // namespace ralc::cli
