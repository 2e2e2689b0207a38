#pragma once
// Private to src/ocp: one table of (value, name) pairs serves both directions of an enum's
// text form.

#include <array>
#include <optional>
#include <string_view>
#include <utility>

namespace vsaopt::ocp::detail {

template <class Enum, std::size_t N>
using EnumNames = std::array<std::pair<Enum, std::string_view>, N>;

template <class Enum, std::size_t N>
std::string_view name_of(const EnumNames<Enum, N>& table, Enum value, std::string_view fallback) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return fallback;
}

template <class Enum, std::size_t N>
std::optional<Enum> value_of(const EnumNames<Enum, N>& table, std::string_view text) {
  for (const auto& [v, name] : table)
    if (name == text) return v;
  return std::nullopt;
}

}  // namespace vsaopt::ocp::detail
