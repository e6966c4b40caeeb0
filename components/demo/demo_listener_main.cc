// ralc_demo_listener: verifies and counts the payloads on demo/chatter.
#include "components/common/runtime/component.h"
#include "components/demo/demo_nodes.h"

int main(int argc, char** argv) {
  using ralc::demo::ListenerOptions;
  return ralc::runtime::RunComponent<ListenerOptions>(
      argc, argv, {"demo_listener", "Verifies and counts the payloads on demo/chatter"},
      [](ralc::runtime::NodeContext& ctx, const ListenerOptions& o) {
        return std::make_unique<ralc::demo::ListenerNode>(ctx, o);
      });
}
