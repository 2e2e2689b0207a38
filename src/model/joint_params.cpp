#include "vsaopt/model/joint_params.hpp"

#include <algorithm>
#include <limits>

namespace vsaopt::model {

double DeflectionLimit::at(double s) const {
  double base = std::numeric_limits<double>::infinity();
  switch (kind) {
    case Kind::none:
      break;
    case Kind::constant:
      base = value;
      break;
    case Kind::equals_sigma:  // eq. (44): φ ≤ σ
      base = s;
      break;
    case Kind::table: {
      if (s <= table.front().first) {
        base = table.front().second;
      } else if (s >= table.back().first) {
        base = table.back().second;
      } else {
        const auto hi = std::upper_bound(table.begin(), table.end(), s,
                                         [](double v, const auto& p) { return v < p.first; });
        const auto lo = hi - 1;
        const double w = (s - lo->first) / (hi->first - lo->first);
        base = lo->second + w * (hi->second - lo->second);
      }
      break;
    }
  }
  return std::min(base, cap);
}

double DeflectionLimit::slope(double s) const {
  if (at(s) == cap) return 0.0;  // the cap holds (or neither bounds: both +∞)
  switch (kind) {
    case Kind::none:
    case Kind::constant:
      return 0.0;
    case Kind::equals_sigma:
      return 1.0;
    case Kind::table: {
      if (s < table.front().first || s >= table.back().first) return 0.0;
      const auto hi = std::upper_bound(table.begin(), table.end(), s,
                                       [](double v, const auto& p) { return v < p.first; });
      const auto lo = hi - 1;
      return (hi->second - lo->second) / (hi->first - lo->first);
    }
  }
  return 0.0;
}

std::string_view to_string(MotorKind kind) {
  switch (kind) {
    case MotorKind::velocity_source:
      return "velocity_source";
    case MotorKind::pt1:
      return "pt1";
    case MotorKind::pt2:
      return "pt2";
    case MotorKind::pt2_jtf:
      return "pt2_jtf";
  }
  return "?";
}

std::string_view to_string(SpringKind kind) {
  switch (kind) {
    case SpringKind::linear:
      return "linear";
    case SpringKind::qa_exponential:
      return "qa_exponential";
    case SpringKind::table:
      return "table";
    case SpringKind::maccepa:
      return "maccepa";
  }
  return "?";
}

}  // namespace vsaopt::model
