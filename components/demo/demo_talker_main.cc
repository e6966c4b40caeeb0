// ralc_demo_talker: publishes checkable payloads on demo/chatter.
#include "components/common/runtime/component.h"
#include "components/demo/demo_nodes.h"

int main(int argc, char** argv) {
  using ralc::demo::TalkerOptions;
  return ralc::runtime::RunComponent<TalkerOptions>(argc, argv,
                                                    {"demo_talker", "Publishes checkable payloads on demo/chatter"},
                                                    [](ralc::runtime::NodeContext& ctx, const TalkerOptions& o) {
                                                      return std::make_unique<ralc::demo::TalkerNode>(ctx, o);
                                                    });
}
