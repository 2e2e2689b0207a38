#pragma once
// Private to src/io: strict reading of one YAML map — every key either read or reported as
// unknown, every value checked, every error an InputError with file, line and key path.

#include <yaml-cpp/yaml.h>

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/units.hpp"

namespace vsaopt::io::detail {

enum class Sign { any, positive, non_negative };

/// What a number means, for messages: "[kg m^2]".
struct Quantity {
  Dimension dimension = Dimension::plain;
  std::string unit;  ///< SI unit shown in messages (may be richer than the dimension's)
  Sign sign = Sign::positive;
};

class MapReader {
 public:
  /// Fails unless `node` is a map. `path` is the key path of the map ("" for the top).
  MapReader(std::string file, YAML::Node node, std::string path);

  bool has(const std::string& key) const;
  /// The node under `key`, marked as read; fails if absent.
  YAML::Node get(const std::string& key);
  MapReader map(const std::string& key);

  double number(const std::string& key, const Quantity& q);
  std::optional<double> optional_number(const std::string& key, const Quantity& q);
  /// A number node (scalar) outside a map, e.g. a list element; `key` names it.
  double number_at(const YAML::Node& node, const std::string& key, const Quantity& q) const;
  long integer(const std::string& key, long min, long max);
  std::string word(const std::string& key, const std::vector<std::string>& allowed);
  std::string text(const std::string& key);

  /// Fails for the first key not in `known`, suggesting the closest known key for a typo.
  /// Called first, so a misspelt key is reported as such rather than as a missing one.
  void expect_keys(const std::vector<std::string>& known) const;
  /// Fails for the first key that was never read.
  void finish() const;
  /// Fails if `key` is present (it does not apply), with `why`.
  void forbid(const std::string& key, const std::string& why) const;

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& message) const;
  [[noreturn]] void fail_missing(const std::string& key, const std::string& expected) const;
  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }

 private:
  std::string file_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> read_;
};

/// "-1", "a map", "a list", "nothing": what the user wrote, for messages.
std::string describe(const YAML::Node& node);
int line_of(const YAML::Node& node);

}  // namespace vsaopt::io::detail
