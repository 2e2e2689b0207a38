#include "vsaopt/io/units.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>

namespace vsaopt::io {
namespace {

struct Unit {
  Dimension dimension;
  std::string_view name;
  double to_si;
};

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::array<Unit, 13> kUnits{{
    {Dimension::angle, "rad", 1.0},
    {Dimension::angle, "deg", kDeg},
    {Dimension::angle, "°", kDeg},
    {Dimension::angle, "mrad", 1e-3},
    {Dimension::angular_velocity, "rad/s", 1.0},
    {Dimension::angular_velocity, "deg/s", kDeg},
    {Dimension::angular_velocity, "°/s", kDeg},
    {Dimension::angular_velocity, "rpm", 2.0 * std::numbers::pi / 60.0},
    {Dimension::time, "s", 1.0},
    {Dimension::time, "ms", 1e-3},
    {Dimension::time, "min", 60.0},
    {Dimension::plain, "", 1.0},
    {Dimension::plain, "", 1.0},
}};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::string_view si_unit(Dimension d) {
  switch (d) {
    case Dimension::angle:
      return "rad";
    case Dimension::angular_velocity:
      return "rad/s";
    case Dimension::time:
      return "s";
    case Dimension::plain:
      return "";
  }
  return "";
}

std::optional<double> parse_quantity(std::string_view text, Dimension d) {
  text = trim(text);
  double value = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  const auto [end, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || end == first || !std::isfinite(value)) return std::nullopt;
  const std::string_view unit = trim(std::string_view(end, static_cast<std::size_t>(last - end)));
  if (unit.empty()) return value;
  for (const Unit& u : kUnits)
    if (u.dimension == d && !u.name.empty() && u.name == unit) return value * u.to_si;
  return std::nullopt;
}

std::string_view trim_blanks(std::string_view text) { return trim(text); }

std::optional<std::pair<double, Dimension>> parse_any_quantity(std::string_view text) {
  for (Dimension d :
       {Dimension::plain, Dimension::angle, Dimension::angular_velocity, Dimension::time})
    if (const auto v = parse_quantity(text, d)) return std::pair{*v, d};
  return std::nullopt;
}

std::string accepted_units(Dimension d) {
  std::string out;
  for (const Unit& u : kUnits) {
    if (u.dimension != d || u.name.empty()) continue;
    if (!out.empty()) out += ", ";
    out += u.name;
  }
  return out;
}

}  // namespace vsaopt::io
