#pragma once
/// @file
/// The one error users see for a bad problem file or flag: file, line, key path, expectation.

#include <stdexcept>
#include <string>

namespace vsaopt::io {

/// what() is one line: "FILE:LINE: KEY: MESSAGE" (line and key omitted when unknown).
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, int line, const std::string& key, const std::string& message)
      : std::runtime_error(format(file, line, key, message)),
        file_(file),
        key_(key),
        message_(message),
        line_(line) {}

  const std::string& file() const { return file_; }  ///< or the flag or argument named
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }  ///< what was expected
  int line() const { return line_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& message);
  std::string file_;
  std::string key_;
  std::string message_;
  int line_;
};

/// `text` as it may appear in a one-line message: in quotes, at most 40 characters, control and
/// non-ASCII bytes shown as '?' — whatever a file held.
std::string quoted(const std::string& text);

/// A valid problem that a command cannot take yet (the CLI exits 3 with what()).
class UnsupportedProblem : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vsaopt::io
