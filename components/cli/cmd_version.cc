#include <fastcdr/config.h>
#include <fastrtps/config.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "components/cli/commands.h"

namespace ralc::cli {

void AddVersionCommand(CLI::App& parent, int& exit_code) {
  auto* cmd = parent.add_subcommand("version", "Print the ralc version, commit and middleware versions");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Print one JSON object");
  cmd->callback([json, &exit_code] {
    const std::string fastcdr = std::to_string(FASTCDR_VERSION_MAJOR) + "." + std::to_string(FASTCDR_VERSION_MINOR) +
                                "." + std::to_string(FASTCDR_VERSION_MICRO);
    if (*json) {
      nlohmann::json j{{"ralc", RALC_VERSION},    {"commit", RALC_GIT_COMMIT},       {"build_type", RALC_BUILD_TYPE},
                       {"compiler", __VERSION__}, {"fastdds", FASTRTPS_VERSION_STR}, {"fastcdr", fastcdr}};
      std::cout << j.dump() << "\n";
    } else {
      std::cout << "ralc " << RALC_VERSION << " (commit " << RALC_GIT_COMMIT << ", " << RALC_BUILD_TYPE << ")\n"
                << "Fast DDS " << FASTRTPS_VERSION_STR << ", Fast CDR " << fastcdr << ", compiler " << __VERSION__
                << "\n";
    }
    exit_code = 0;
  });
}

}  // namespace ralc::cli
