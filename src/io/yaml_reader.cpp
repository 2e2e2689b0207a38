#include "yaml_reader.hpp"

#include <algorithm>
#include <charconv>

namespace vsaopt::io::detail {

int line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  return quoted(node.Scalar());  // messages are one printable line, whatever the file held
}

namespace {

/// Levenshtein distance, for "did you mean" on misspelt keys.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

MapReader::MapReader(std::string file, YAML::Node node, std::string path)
    : file_(std::move(file)), node_(std::move(node)), path_(std::move(path)) {
  if (!node_.IsMap())
    throw InputError(file_, line_of(node_), path_,
                     "expected a map of keys, got " + describe(node_));
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    if (!seen.insert(key).second)
      throw InputError(file_, line_of(kv.first), key_path(key), "duplicate key");
  }
}

std::string MapReader::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void MapReader::fail(const YAML::Node& at, const std::string& key,
                     const std::string& message) const {
  const int line = at.IsDefined() ? line_of(at) : line_of(node_);
  throw InputError(file_, line, key_path(key), message);
}

void MapReader::fail_missing(const std::string& key, const std::string& expected) const {
  throw InputError(file_, line_of(node_), key_path(key), "missing; expected " + expected);
}

bool MapReader::has(const std::string& key) const {
  for (const auto& kv : node_)
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return true;
  return false;
}

YAML::Node MapReader::get(const std::string& key) {
  for (const auto& kv : node_) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) {
      read_.insert(key);
      return kv.second;
    }
  }
  fail_missing(key, "a value");
}

MapReader MapReader::map(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsMap()) fail(n, key, "expected a map of keys, got " + describe(n));
  return MapReader(file_, n, key_path(key));
}

double MapReader::number_at(const YAML::Node& n, const std::string& key, const Quantity& q) const {
  std::string expected = q.sign == Sign::positive       ? "a positive number"
                         : q.sign == Sign::non_negative ? "a number >= 0"
                                                        : "a finite number";
  if (!q.unit.empty()) expected += " [" + q.unit + "]";
  if (q.dimension != Dimension::plain)
    expected += " (or with a unit: " + accepted_units(q.dimension) + ")";
  if (!n.IsScalar()) fail(n, key, "expected " + expected + ", got " + describe(n));
  const std::optional<double> v = parse_quantity(n.Scalar(), q.dimension);
  if (!v) fail(n, key, "expected " + expected + ", got " + describe(n));
  if ((q.sign == Sign::positive && !(*v > 0.0)) || (q.sign == Sign::non_negative && *v < 0.0))
    fail(n, key, "expected " + expected + ", got " + describe(n));
  return *v;
}

double MapReader::number(const std::string& key, const Quantity& q) {
  if (!has(key)) {
    std::string expected = "a number";
    if (!q.unit.empty()) expected += " [" + q.unit + "]";
    fail_missing(key, expected);
  }
  return number_at(get(key), key, q);
}

std::optional<double> MapReader::optional_number(const std::string& key, const Quantity& q) {
  if (!has(key)) return std::nullopt;
  return number(key, q);
}

long MapReader::integer(const std::string& key, long min, long max) {
  const YAML::Node n = get(key);
  const std::string expected =
      "a whole number from " + std::to_string(min) + " to " + std::to_string(max);
  if (!n.IsScalar()) fail(n, key, "expected " + expected + ", got " + describe(n));
  const std::string& s = n.Scalar();
  long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v < min || v > max)
    fail(n, key, "expected " + expected + ", got " + describe(n));
  return v;
}

std::string MapReader::word(const std::string& key, const std::vector<std::string>& allowed) {
  const YAML::Node n = get(key);
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : " | ") + a;
  if (n.IsScalar()) {
    for (const std::string& a : allowed)
      if (n.Scalar() == a) return a;
  }
  fail(n, key, "expected one of " + list + ", got " + describe(n));
}

std::string MapReader::text(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsScalar()) fail(n, key, "expected a text, got " + describe(n));
  return n.Scalar();
}

void MapReader::expect_keys(const std::vector<std::string>& known) const {
  for (const auto& kv : node_) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string hint;
    std::size_t best = 3;  // suggest only close matches
    for (const std::string& k : known) {
      const std::size_t d = edit_distance(key, k);
      if (d < best) {
        best = d;
        hint = "; did you mean '" + k + "'?";
      }
    }
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw InputError(file_, line_of(kv.first), key_path(key),
                     "unknown key" + (hint.empty() ? " (known here: " + list + ")" : hint));
  }
}

void MapReader::finish() const {
  for (const auto& kv : node_) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    if (read_.count(key) == 0) {
      const int line = line_of(kv.first);
      throw InputError(file_, line, key_path(key), "unknown key (see docs/file-format.md)");
    }
  }
}

void MapReader::forbid(const std::string& key, const std::string& why) const {
  for (const auto& kv : node_)
    if (kv.first.IsScalar() && kv.first.Scalar() == key)
      throw InputError(file_, line_of(kv.first), key_path(key), why);
}

}  // namespace vsaopt::io::detail
