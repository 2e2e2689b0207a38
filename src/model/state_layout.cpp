#include "vsaopt/model/state_layout.hpp"

#include <stdexcept>

namespace vsaopt::model {

int StateLayout::find(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int StateLayout::index(std::string_view name) const {
  const int i = find(name);
  if (i < 0) throw std::out_of_range("state layout has no component '" + std::string(name) + "'");
  return i;
}

}  // namespace vsaopt::model
