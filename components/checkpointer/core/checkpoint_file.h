#pragma once

// Checkpoint files and the directory that keeps them (issue #8; docs/checkpoints.md). Pure C++ (no DDS).
//
// A file, little-endian:
//   8 bytes          magic "RALCCKPT"
//   4 bytes          N, the header's length
//   4 bytes          CRC-32 (zlib) of the header's bytes
//   N bytes          Header (checkpoint.proto)
//   body_size bytes  Checkpoint (checkpoint.proto), CRC-32 in the header
//
// Written atomically: a temporary file beside the final name (".NAME.tmp"), fsync, rename, fsync of the
// directory — a reader sees the whole old state or the whole new one, never a part, whenever the writer
// dies. Reading verifies everything (magic, header CRC, format version, body length and CRC, parse) and
// names the file and the fault in the error.
//
// A directory (normally `ralc explore --out DIR`'s DIR/checkpoints/): one file per completed region,
// `ckpt_SSSSSS_region_RRRR.ralcckpt` (S the sequence, R the region), and `manifest.json`, an index
// rewritten (atomically too) after each write. The files are the truth: loading scans them, newest
// sequence first, and takes the first that verifies; a damaged file is skipped with its error, never
// overwritten (a new checkpoint always takes the next sequence number) and never counted for retention.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "components/checkpointer/proto/checkpoint.pb.h"

namespace ralc::checkpointer {

inline constexpr std::uint32_t kFormatVersion = 1;
inline constexpr char kFileSuffix[] = ".ralcckpt";

// A file that cannot be read or does not verify.
class CheckpointError : public std::runtime_error {
 public:
  CheckpointError(const std::string& path, const std::string& what)
      : std::runtime_error(path + ": " + what), path_(path), what_(what) {}
  const std::string& path() const { return path_; }
  const std::string& fault() const { return what_; }

 private:
  std::string path_, what_;
};

struct LoadedCheckpoint {
  std::string path;
  checkpoint::Header header;
  checkpoint::Checkpoint body;
};

// Fills header.format_version, body_size and body_crc32 (the caller sets the rest) and writes `path`
// atomically. std::system_error on an I/O failure (the temporary file is removed).
void WriteCheckpointFile(const std::string& path, checkpoint::Header header, const checkpoint::Checkpoint& body);

// Reads and verifies. CheckpointError naming the fault: missing, truncated, not a checkpoint, a header or
// body checksum mismatch, a format version this build does not know, a body that does not parse.
LoadedCheckpoint ReadCheckpointFile(const std::string& path);
// The same from a file's bytes (`path` names it in errors).
LoadedCheckpoint DecodeCheckpoint(const std::string& bytes, const std::string& path);
// Only the header (its own CRC and version checked; the body not read).
checkpoint::Header ReadCheckpointHeader(const std::string& path);

// zlib deflate / inflate of a grid's cells (checkpoint::Grid.cells_zlib). Inflate: std::runtime_error on
// damaged data or a size other than `expected_size`.
std::string Deflate(const std::string& raw);
std::string Inflate(const std::string& compressed, std::size_t expected_size);

struct CheckpointEntry {
  std::string path;
  std::string file;  // name in the directory
  std::uint64_t sequence = 0;
  std::uint32_t region_id = 0;  // from the name
};

struct VerifyResult {
  std::vector<LoadedCheckpoint> good;  // newest first (headers and bodies)
  std::vector<CheckpointError> bad;    // files that do not verify
  std::vector<std::string> leftovers;  // temporary files of interrupted writes (harmless)
  // manifest.json does not parse or is not one (a damaged file: `ralc checkpoint verify` fails on it).
  std::optional<std::string> manifest_error;
  // manifest.json is missing or lists other files than the directory holds (a writer stopped between a
  // checkpoint and its manifest: the files are the truth, nothing is lost; a warning).
  std::optional<std::string> manifest_stale;
};

class CheckpointDir {
 public:
  // `retention`: checkpoints that verify kept after a write (0: all).
  explicit CheckpointDir(std::string dir, int retention = 0);

  const std::string& dir() const { return dir_; }

  // The checkpoint files, newest sequence first (whether or not they verify).
  std::vector<CheckpointEntry> List() const;

  // Writes the next checkpoint (sequence = the largest in the directory + 1, header.sequence set; the
  // wall clock as created_unix_ns when unset),
  // re-reads it, rewrites the manifest, removes temporary files of interrupted writes and, beyond the
  // retention, the oldest checkpoints that verify. Creates the directory. Returns the path.
  std::string Write(checkpoint::Header header, const checkpoint::Checkpoint& body);

  // The newest checkpoint that verifies; the newer ones that did not, with their errors, in `skipped`.
  // nullopt when none does.
  std::optional<LoadedCheckpoint> LoadLatest(std::vector<CheckpointError>* skipped = nullptr) const;

  // Every file checked, and the manifest against the files.
  VerifyResult Verify() const;

 private:
  void WriteManifest(const std::vector<LoadedCheckpoint>& good) const;

  std::string dir_;
  int retention_;
};

// The temporary file of an interrupted atomic write (".NAME.tmp", the checkpoint's or the manifest's).
bool IsLeftover(const std::string& name);

// "ckpt_000003_region_0002.ralcckpt" -> {3, 2}; nullopt for any other name.
std::optional<std::pair<std::uint64_t, std::uint32_t>> ParseCheckpointName(const std::string& file);
std::string CheckpointName(std::uint64_t sequence, std::uint32_t region_id);

}  // namespace ralc::checkpointer
