#pragma once
/// @file
/// Named components of a state vector, so solver code never uses a bare magic index.

#include <string>
#include <string_view>
#include <vector>

namespace vsaopt::model {

/// The ordered names of a state vector (the paper's Table 2, row 2, for the joint models).
class StateLayout {
 public:
  StateLayout() = default;
  explicit StateLayout(std::vector<std::string> names) : names_(std::move(names)) {}

  int size() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  const std::string& name(int i) const { return names_.at(static_cast<std::size_t>(i)); }

  /// Index of the component called `name`; -1 if this layout has none.
  int find(std::string_view name) const;
  /// Index of the component called `name`; throws std::out_of_range if absent.
  int index(std::string_view name) const;
  bool contains(std::string_view name) const { return find(name) >= 0; }

 private:
  std::vector<std::string> names_;
};

}  // namespace vsaopt::model
