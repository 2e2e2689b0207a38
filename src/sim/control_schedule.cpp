#include "vsaopt/sim/control_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vsaopt::sim {

void ControlSchedule::check() const {
  if (values_.empty() || breakpoints_.size() != values_.size() + 1)
    throw std::invalid_argument("control schedule needs one level per segment");
  if (breakpoints_.front() != 0.0) throw std::invalid_argument("control schedule must start at 0");
  for (std::size_t k = 0; k + 1 < breakpoints_.size(); ++k) {
    if (!std::isfinite(breakpoints_[k + 1]) || !(breakpoints_[k + 1] > breakpoints_[k]))
      throw std::invalid_argument("control times must be finite and strictly increasing (at " +
                                  std::to_string(breakpoints_[k + 1]) + " s)");
  }
  const auto m = values_.front().size();
  for (std::size_t k = 0; k < values_.size(); ++k) {
    if (values_[k].size() != m || rates_[k].size() != m)
      throw std::invalid_argument("control levels differ in dimension");
    if (!values_[k].allFinite() || !rates_[k].allFinite())
      throw std::invalid_argument("control levels must be finite");
  }
}

ControlSchedule ControlSchedule::piecewise_constant(std::vector<double> breakpoints,
                                                    std::vector<Vector> levels) {
  ControlSchedule c;
  c.breakpoints_ = std::move(breakpoints);
  c.values_ = std::move(levels);
  c.rates_.reserve(c.values_.size());
  for (const Vector& v : c.values_) c.rates_.push_back(Vector::Zero(v.size()));
  c.check();
  return c;
}

ControlSchedule ControlSchedule::sampled(const std::vector<double>& times,
                                         const std::vector<Vector>& values, Hold hold) {
  if (times.size() < 2 || times.size() != values.size())
    throw std::invalid_argument("a sampled control needs at least two samples, one value each");
  ControlSchedule c;
  c.breakpoints_ = times;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) {
    c.values_.push_back(values[k]);
    if (hold == Hold::linear && values[k + 1].size() == values[k].size()) {
      c.rates_.push_back((values[k + 1] - values[k]) / (times[k + 1] - times[k]));
    } else {
      c.rates_.push_back(Vector::Zero(values[k].size()));
    }
  }
  c.check();
  return c;
}

int ControlSchedule::segment_at(double t) const {
  const auto it = std::upper_bound(breakpoints_.begin() + 1, breakpoints_.end() - 1, t);
  return static_cast<int>(it - breakpoints_.begin()) - 1;
}

Vector ControlSchedule::at(double t) const {
  const int k = segment_at(t);
  return value(k) + (t - start(k)) * rate(k);
}

ControlSchedule bang_bang(const std::vector<double>& switch_times, Level first, double u_min,
                          double u_max, double t_f, std::optional<double> stiffness,
                          double rest_until) {
  if (!(std::isfinite(u_min) && std::isfinite(u_max) && u_min < u_max))
    throw std::invalid_argument("bang-bang bounds need u_min < u_max");
  if (!(rest_until >= 0.0 && rest_until < t_f))
    throw std::invalid_argument("rest_until " + std::to_string(rest_until) +
                                " s is not inside [0, t_f)");
  if (rest_until > 0.0 && !(u_min <= 0.0 && 0.0 <= u_max))
    throw std::invalid_argument("a rest arc needs u = 0 within the motor-velocity bounds");
  auto level = [&](double value) {
    Vector u(stiffness ? 2 : 1);
    u[0] = value;
    if (stiffness) u[1] = *stiffness;
    return u;
  };
  std::vector<double> breakpoints{0.0};
  std::vector<Vector> levels;
  if (rest_until > 0.0) {
    breakpoints.push_back(rest_until);
    levels.push_back(level(0.0));
  }
  for (double t : switch_times) {
    if (!(t > rest_until && t < t_f))
      throw std::invalid_argument("switch time " + std::to_string(t) + " s is not inside (" +
                                  (rest_until > 0.0 ? "rest_until" : "0") + ", t_f)");
    breakpoints.push_back(t);
  }
  breakpoints.push_back(t_f);
  bool upper = first == Level::upper;
  for (std::size_t k = levels.size(); k + 1 < breakpoints.size(); ++k, upper = !upper)
    levels.push_back(level(upper ? u_max : u_min));
  return ControlSchedule::piecewise_constant(std::move(breakpoints), std::move(levels));
}

}  // namespace vsaopt::sim
