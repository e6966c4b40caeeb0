#pragma once

// Shared by the libFuzzer targets (tests/fuzz; docs/testing.md "Fuzzing"). Each target feeds its input to
// a loader and accepts only the loader's documented errors; any other exception, a crash, a leak or
// undefined behaviour is a finding (libFuzzer stops and writes the input as crash-*).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace ralc::fuzz {

inline std::string AsString(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A directory of this process's own under $TMPDIR (or /tmp), removed at exit, for loaders that read
// files by path.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/ralc_fuzz_XXXXXX";
    if (::mkdtemp(templ.data()) == nullptr) std::abort();
    static const std::string keep = templ;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return std::filesystem::path(templ);
  }();
  return dir;
}

// Writes `bytes` to ScratchDir()/name and returns the path.
inline std::string WriteScratch(const std::string& name, const std::string& bytes) {
  const std::string path = (ScratchDir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) std::abort();
  return path;
}

}  // namespace ralc::fuzz
