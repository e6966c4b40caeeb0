// A checkpoint's body (checkpoint.proto's Checkpoint) restored into the pose graph back end, the global
// map and the region manager, as their components do on `ralc explore --resume` or a restart. The CRCs
// of a file keep a fuzzer from reaching this (fuzz_checkpoint_file.cc), so the body is the input here.
// Accepted errors: a body that does not parse; std::invalid_argument from a Restore (which changes
// nothing then).

#include <cstddef>
#include <cstdint>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "tests/fuzz/checkpoint_restore.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ralc::checkpoint::Checkpoint body;
  if (!body.ParseFromArray(data, static_cast<int>(size))) return 0;
  ralc::fuzz::RestoreEverySection(body);
  return 0;
}
