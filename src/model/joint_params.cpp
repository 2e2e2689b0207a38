#include "vsaopt/model/joint_params.hpp"

#include <algorithm>
#include <limits>

namespace vsaopt::model {

double DeflectionLimit::at(double s) const {
  switch (kind) {
    case Kind::none:
      return std::numeric_limits<double>::infinity();
    case Kind::constant:
      return value;
    case Kind::equals_sigma:  // eq. (44): φ ≤ σ
      return s;
    case Kind::table: {
      if (s <= table.front().first) return table.front().second;
      if (s >= table.back().first) return table.back().second;
      const auto hi = std::upper_bound(table.begin(), table.end(), s,
                                       [](double v, const auto& p) { return v < p.first; });
      const auto lo = hi - 1;
      const double w = (s - lo->first) / (hi->first - lo->first);
      return lo->second + w * (hi->second - lo->second);
    }
  }
  return std::numeric_limits<double>::infinity();
}

double DeflectionLimit::slope(double s) const {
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
  return kind == SpringKind::linear ? "linear" : "qa_exponential";
}

}  // namespace vsaopt::model
