#include <iostream>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/common/dds/participant.h"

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
}

}  // namespace ralc::cli
