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

std::string quoted(const std::string& text) {
  std::string s = text.size() > 40 ? text.substr(0, 37) + "..." : text;
  for (char& ch : s)
    if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) >= 0x7f) ch = '?';
  return "'" + s + "'";
}

}  // namespace vsaopt::io
