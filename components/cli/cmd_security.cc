// `ralc security init DIR`, `ralc security profile DIR IDENTITY` and `ralc security show DIR` (docs/security.md).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/common/core/files.h"
#include "components/common/dds/participant.h"
#include "components/launch/core/process.h"
#include "components/security/core/security.h"

namespace ralc::cli {
namespace {

int RunOpenssl(const std::vector<std::string>& argv, std::string* output) {
  try {
    const auto r =
        launch::RunToCompletion(launch::SpawnSpec{argv[0], {argv.begin() + 1, argv.end()}, {}}, /*timeout_s=*/60);
    *output = r.output;
    if (r.status.success()) return 0;
    return r.status.code == 0 ? 1 : r.status.code;
  } catch (const std::exception& e) {  // not installed
    *output = std::string(e.what()) + " (install the Debian package openssl)";
    return 127;
  }
}

// "MIN-MAX" or "ID".
void ParseDomains(const std::string& text, security::DocumentOptions& o) {
  int a = 0, b = 0;
  char dash = 0, extra = 0;
  std::istringstream in(text);
  if ((in >> a) && !(in >> dash)) {
    o.domain_min = o.domain_max = a;
    return;
  }
  std::istringstream again(text);
  if ((again >> a >> dash >> b) && dash == '-' && !(again >> extra)) {
    o.domain_min = a, o.domain_max = b;
    return;
  }
  throw common::InputError("", "--domains", "MIN-MAX or ID, got '" + text + "'");
}

}  // namespace

void AddSecurityCommand(CLI::App& parent, int& exit_code) {
  auto* cmd = parent.add_subcommand("security", "DDS Security: credentials and documents for a secured stack");
  cmd->require_subcommand(1);

  struct InitFlags {
    security::InitOptions options;
    std::string domains = "0-232";
  };
  auto f = std::make_shared<InitFlags>();
  auto* init = cmd->add_subcommand(
      "init", "Create a CA, one identity per component and tool role, the governance and the permissions, signed");
  init->add_option("dir", f->options.dir, "Directory to write (created; keys readable by you only)")->required();
  init->add_option("--identities", f->options.identities, "Only these identities (default: all; see `show`)")
      ->delimiter(',');
  init->add_option("--domains", f->domains, "Domain ids the documents allow: MIN-MAX or ID (default 0-232)");
  init->add_option("--days", f->options.days, "Certificate validity in days (default 3650)");
  init->add_option("--organization", f->options.documents.organization, "O= of every subject (default ralc)");
  init->add_flag("--force", f->options.force, "Replace the directory's CA and every identity it signed");
  init->callback([f, &exit_code] {
    try {
      ParseDomains(f->domains, f->options.documents);
      const auto report = security::Init(f->options, RunOpenssl);
      std::printf("%s: CA, governance and %zu identities (", f->options.dir.c_str(), report.identities.size());
      for (std::size_t i = 0; i < report.identities.size(); ++i) {
        std::printf("%s%s", i == 0 ? "" : ", ", report.identities[i].c_str());
      }
      std::printf(")\nrun a secured stack: ralc explore --security %s ...  (or ralc launch STACK --security %s)\n",
                  f->options.dir.c_str(), f->options.dir.c_str());
      std::printf("tools: RALC_SECURITY_DIR=%s ralc node list\nkeep %s/ca.key offline once the identities exist\n",
                  f->options.dir.c_str(), f->options.dir.c_str());
      exit_code = common::kExitOk;
    } catch (const common::InputError& e) {
      std::cerr << "ralc security init: error: " << e.what() << std::endl;
      exit_code = common::kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "ralc security init: " << e.what() << std::endl;
      exit_code = common::kExitFailure;
    }
  });

  struct ProfileFlags {
    std::string dir, identity, base, out;
  };
  auto pf = std::make_shared<ProfileFlags>();
  auto* profile = cmd->add_subcommand(
      "profile", "Write a Fast DDS XML profile with one identity's credentials (for a program of your own)");
  profile->add_option("dir", pf->dir, "A directory made by `init`")->required();
  profile->add_option("identity", pf->identity, "The identity to take (see `show`)")->required();
  profile->add_option("--base", pf->base, "The profile to start from (default: the localhost-only profile)");
  profile->add_option("-o,--output", pf->out, "Write here (default: print)");
  profile->callback([pf, &exit_code] {
    try {
      const std::string base_path = pf->base.empty() ? dds::DefaultProfileFile() : pf->base;
      std::ifstream in(base_path);
      if (!in) throw common::InputError(base_path, "", "cannot read the base profile");
      std::stringstream text;
      text << in.rdbuf();
      std::string xml;
      try {
        xml = security::SecureProfileXml(text.str(), security::ParticipantProperties(pf->dir, pf->identity));
      } catch (const common::InputError& e) {
        if (!e.file().empty()) throw;
        throw common::InputError(base_path, e.key(), e.what());
      }
      if (pf->out.empty()) {
        std::cout << xml;
      } else {
        common::ReplaceFile(pf->out, xml);
        std::cerr << pf->out << ": profile ralc_participant with identity " << pf->identity << " of " << pf->dir
                  << " (UDP only)\n";
      }
      exit_code = common::kExitOk;
    } catch (const common::InputError& e) {
      std::cerr << "ralc security profile: error: " << e.what() << std::endl;
      exit_code = common::kExitBadInput;
    }
  });

  auto dir = std::make_shared<std::string>();
  auto* show = cmd->add_subcommand("show", "The identities and what each may publish and subscribe");
  show->add_option("dir", *dir, "A directory made by `init` (default: every identity `init` makes)");
  show->callback([dir, &exit_code] {
    std::vector<std::string> present;
    if (!dir->empty()) present = security::IdentitiesIn(*dir);
    for (const auto& g : security::Grants()) {
      const bool here = dir->empty() || std::find(present.begin(), present.end(), g.identity) != present.end();
      if (!here) continue;
      std::printf("%s: %s\n", g.identity.c_str(), g.description.c_str());
      for (const bool publish : {true, false}) {
        std::string list;
        for (const auto& t : publish ? g.publish : g.subscribe) list += (list.empty() ? "" : " ") + t;
        std::printf("  %-10s %s\n", publish ? "publish" : "subscribe", list.empty() ? "-" : list.c_str());
      }
    }
    exit_code = common::kExitOk;
  });
}

}  // namespace ralc::cli
