#include "components/common/core/errors.h"

namespace ralc::common {

InputError::InputError(std::string file, std::string key, const std::string& message, int line)
    : std::runtime_error(Format(file, key, message, line)), file_(std::move(file)), key_(std::move(key)), line_(line) {}

std::string InputError::Format(const std::string& file, const std::string& key, const std::string& message, int line) {
  std::string out = file.empty() ? std::string("command line") : file;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!key.empty()) out += "key '" + key + "': ";
  out += message;
  return out;
}

}  // namespace ralc::common
