// ralc_checkpointer: per-region checkpoints and their restore (components/checkpointer, docs/checkpoints.md).
#include "components/checkpointer/node/checkpointer_node.h"
#include "components/common/runtime/component.h"

int main(int argc, char** argv) {
  using ralc::checkpointer::CheckpointerNodeOptions;
  return ralc::runtime::RunComponent<CheckpointerNodeOptions>(
      argc, argv, {"checkpointer", "Per-region checkpoints: saves on region completion, restores on recovery"},
      [](ralc::runtime::NodeContext& ctx, const CheckpointerNodeOptions& o) {
        return std::make_unique<ralc::checkpointer::CheckpointerNode>(ctx, o);
      });
}
