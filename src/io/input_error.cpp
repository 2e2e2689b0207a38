#include "vsaopt/io/input_error.hpp"

namespace vsaopt::io {

std::string InputError::format(const std::string& file, int line, const std::string& key,
                               const std::string& message) {
  std::string out;
  out.reserve(file.size() + key.size() + message.size() + 16);
  out.append(file);
  if (line > 0) out.append(":").append(std::to_string(line));
  out.append(": ");
  if (!key.empty()) out.append(key).append(": ");
  out.append(message);
  return out;
}

}  // namespace vsaopt::io
