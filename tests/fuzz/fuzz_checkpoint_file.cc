// Checkpoint files (components/checkpointer/core/checkpoint_file.h): magic, lengths, CRCs, version and
// the protobuf parse. Accepted errors: CheckpointError. A file that verifies is restored as the stack
// restores it (fuzz_checkpoint_state.cc's Restore), where only std::invalid_argument is accepted.

#include <cstddef>
#include <cstdint>
#include <string>

#include "components/checkpointer/core/checkpoint_file.h"
#include "tests/fuzz/checkpoint_restore.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto c = ralc::checkpointer::DecodeCheckpoint(ralc::fuzz::AsString(data, size), "fuzz.ralcckpt");
    ralc::fuzz::RestoreEverySection(c.body);
  } catch (const ralc::checkpointer::CheckpointError&) {
  }
  return 0;
}
