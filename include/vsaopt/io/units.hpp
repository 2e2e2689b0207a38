#pragma once
/// @file
/// Numbers with units at the I/O boundary: "9 deg", "65 deg/s", "0.8 s". Inside, SI only.

#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace vsaopt::io {

enum class Dimension {
  angle,             ///< rad (also deg, mrad)
  angular_velocity,  ///< rad/s (also deg/s, rpm)
  time,              ///< s (also ms, min)
  plain,             ///< no unit accepted
};

/// The SI unit of a dimension, for messages: "rad", "rad/s", "s", "".
std::string_view si_unit(Dimension d);

/// Parses "<number>[ ]<unit>" or a bare number (taken as SI) into SI. Returns nullopt if the
/// text is no finite number or the unit does not fit the dimension.
std::optional<double> parse_quantity(std::string_view text, Dimension d);

/// A number with any unit vsaopt knows (or none) in SI, and the dimension its unit gives
/// (`plain` for a bare number): for values whose key says nothing of their dimension (a design
/// variable, a swept value). nullopt if the text is no finite number or the unit is unknown.
std::optional<std::pair<double, Dimension>> parse_any_quantity(std::string_view text);

/// `text` without the blanks (spaces, tabs) at either end: how values are read at the boundary.
std::string_view trim_blanks(std::string_view text);

/// The units accepted for a dimension, for messages: "rad, deg, mrad".
std::string accepted_units(Dimension d);

}  // namespace vsaopt::io
