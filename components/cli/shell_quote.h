#pragma once

// Quoting for the `/bin/sh -c` command lines the bench commands start their runs with.
#include <string>

namespace ralc::cli {

// `s` as one single-quoted shell word (a ' inside becomes '\'').
inline std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace ralc::cli
