#include "vsaopt/sto/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sensitivity_dynamics.hpp"
#include "vsaopt/pmp/costates_along.hpp"

namespace vsaopt::sto {
namespace {

using model::ConstVectorRef;
using model::Matrix;
using model::MatrixRef;
using model::Mode;
using model::VectorRef;

Vector level_input(const model::JointModel& m, double u) {
  Vector v(m.input_dim());
  v[0] = u;
  if (m.input_dim() > 1) v[1] = m.params().spring.preset();
  return v;
}

/// A state component whose extremes on every arc the search keeps: q for a hit or a joint range,
/// θ̇ for a PD motor's velocity limit. The zeros of its rate (`watch`, an index of sim::Crossing)
/// are its interior extrema.
struct Tracked {
  int state = 0;
  int watch = 0;
};

/// The watch functions of an arc: φ̇ (index 0, the deflection extrema), then the rate of each
/// tracked component, then the hit margin a(x) (`hit`, −1 without a hit).
struct Watches {
  std::vector<Tracked> tracked;
  int hit = -1;
};

Watches watches_of(const model::JointModel& model, const ocp::Objective& objective) {
  Watches w;
  int next = 1;
  if (ocp::ends_at_hit(objective) || model.params().link.range)
    w.tracked.push_back({model.q_index(), next++});
  if (model.bounds_motor_velocity()) w.tracked.push_back({model.theta_dot_index(), next++});
  if (ocp::ends_at_hit(objective)) w.hit = next++;
  return w;
}

/// The options every arc is simulated with: the state steers the steps (sensitivities follow
/// them), the watch functions of watches_of (rates from f, so exact at the kinks of a torque
/// clip too), no quadrature, `auto` resolved once for the joint (the augmented system has its
/// spectrum), not per arc.
sim::SimOptions arc_options(const model::JointModel& model, const sim::SimOptions& options,
                            double t_f, const ocp::Objective& objective) {
  const int n = model.state_dim();
  sim::SimOptions o = options;
  o.samples = 2;
  o.error_controlled_states = n;
  if (o.method == sim::Method::automatic && !model.is_linear())
    o.method = sim::fastest_adaptive_method(model, t_f);
  o.watch = [&model, n](const Vector& z, const Vector& u) {
    return model.deflection_rate(z.head(n), u);
  };
  o.more_watches.clear();
  const Watches w = watches_of(model, objective);
  // The rates of the tracked components: q̇ is a state itself, θ̈ comes from f.
  for (const Tracked& t : w.tracked) {
    if (t.state == model.q_index()) {
      const int iv = model.q_dot_index();
      o.more_watches.push_back([iv](const Vector& z, const Vector&) { return z[iv]; });
    } else {
      o.more_watches.push_back([&model, n](const Vector& z, const Vector& u) {
        return model.motor_acceleration(z.head(n), u);
      });
    }
  }
  if (w.hit >= 0)
    o.more_watches.push_back([&model, n, objective](const Vector& z, const Vector&) {
      return ocp::hit_margin(objective, model, z.head(n));
    });
  o.quadrature = {};
  return o;
}

// Grid of the stored first arc: ~0.4 ms on the QA throw's horizon, about one integrator step at
// the search tolerance, so an evaluation continues it for a few steps. It grows by at least an
// eighth of the horizon at a time (each extension restarts the integrator).
constexpr int kFirstArcCells = 1024;
constexpr int kFirstArcGrowth = kFirstArcCells / 8;

}  // namespace

double hit_frequency(const model::JointModel& model, double horizon) {
  const double omega = model.natural_frequency(model.params().spring.preset());
  return std::isfinite(omega) && omega > 0.0 ? omega : 1.0 / horizon;
}

std::optional<FirstArc> start_first_arc(const model::JointModel& model, sim::Level first,
                                        double u_min, double u_max, double horizon,
                                        const sim::SimOptions& options,
                                        const ocp::Objective& objective) {
  if (!(horizon > 0.0)) return std::nullopt;
  FirstArc a;
  a.level = first;
  a.u = level_input(model, first == sim::Level::upper ? u_max : u_min);
  a.horizon = horizon;
  a.spacing = horizon / kFirstArcCells;
  a.options = arc_options(model, options, horizon, objective);
  a.grid.t = {0.0};
  a.grid.x = model.initial_state().transpose();
  return a;
}

bool extend_first_arc(const model::JointModel& model, FirstArc& arc, double until) {
  const double t0 = arc.grid.t.back();
  const int done = static_cast<int>(arc.grid.t.size()) - 1;  // cells stored
  const int wanted = static_cast<int>(std::ceil((std::min(until, arc.horizon) - t0) / arc.spacing));
  const int cells = std::min(std::max(wanted, kFirstArcGrowth), kFirstArcCells - done);
  if (cells <= 0) return true;
  sim::SimOptions o = arc.options;
  o.samples = cells + 1;
  const double length = done + cells == kFirstArcCells ? arc.horizon - t0 : cells * arc.spacing;
  const Vector x0 = arc.grid.x.bottomRows(1).transpose();
  const sim::SimResult r =
      sim::simulate(model, x0, sim::ControlSchedule::piecewise_constant({0.0, length}, {arc.u}), o);
  if (!r.ok) return false;
  const Eigen::Index rows = arc.grid.x.rows();
  arc.grid.x.conservativeResize(rows + cells, Eigen::NoChange);
  arc.grid.x.bottomRows(cells) = r.trajectory.x.bottomRows(cells);
  for (int j = 1; j <= cells; ++j)
    arc.grid.t.push_back(t0 + r.trajectory.t[static_cast<std::size_t>(j)]);
  for (sim::Crossing c : r.watch_crossings) {
    c.t += t0;
    arc.extrema.push_back(std::move(c));
  }
  return true;
}

SwitchingEvaluation evaluate_switching(const model::JointModel& model,
                                       const std::vector<double>& tau, sim::Level first,
                                       double u_min, double u_max, double t_f,
                                       const sim::SimOptions& options, bool with_gradients,
                                       FirstArc* first_arc, const ocp::Objective& objective) {
  SwitchingEvaluation out;
  if (model.params().spring.friction.coulomb != 0.0) {
    out.message = "switch-time gradients do not cover Coulomb friction (its jumps need saltation)";
    return out;
  }
  const int n = model.state_dim();
  const int count = with_gradients ? static_cast<int>(tau.size()) : 0;
  const int switches = static_cast<int>(tau.size());
  // Arc k carries only the sensitivities of the switches before it (the others are still 0):
  // the first arc is a plain simulation, the last one carries all. Each arc's augmented system
  // is made when the arc is simulated: their layouts cost O(switches²) names in all (3 s of a
  // sanitizer build at 1000 switches), which the simulations' deadline checks then interleave.
  const int i_theta = model.theta_index(), i_q = model.q_index();

  // Arc k runs from b[k] to b[k+1] on level k; switch j sits at b[j+1].
  std::vector<double> b{0.0};
  for (double t : tau) b.push_back(std::clamp(t, b.back(), t_f));
  b.push_back(t_f);
  auto level = [&](int k) {
    const bool upper = (first == sim::Level::upper) == (k % 2 == 0);
    return level_input(model, upper ? u_max : u_min);
  };

  const sim::SimOptions o = arc_options(model, options, t_f, objective);
  const bool hitting = ocp::ends_at_hit(objective);
  const double reach = hitting ? ocp::hit_reach(objective, model) : 0.0;
  const Watches watches = watches_of(model, objective);
  const std::size_t tracked = watches.tracked.size();
  // ∂x_i/∂τ_j at a point: S_j,i, plus the switch's own term ẋ_i where the point is the switch.
  auto state_gradient = [&](const Vector& zz, int i, int switches_before, int own, double rate) {
    Vector g = Vector::Zero(count);
    for (int j = 0; j < switches_before; ++j) g[j] = zz[n * (j + 1) + i];
    if (own >= 0) g[own] = rate;
    return g;
  };
  // Per tracked component: the arc's highest and lowest value so far.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<ArcExtreme> high(tracked), low(tracked);
  std::vector<Vector> start_state_gradient(tracked, Vector::Zero(count));
  auto consider_state = [&](std::size_t c, double t, const Vector& zz, const Vector& grad,
                            double d_final_time = 0.0) {
    const double v = zz[watches.tracked[c].state];
    if (v > high[c].value) high[c] = ArcExtreme{t, v, grad, d_final_time};
    if (v < low[c].value) low[c] = ArcExtreme{t, v, grad, d_final_time};
  };
  // The arc's extremes so far into `out`, per tracked component (q, θ̇).
  auto store_extremes = [&](const std::vector<ArcExtreme>& hi, const std::vector<ArcExtreme>& lo) {
    for (std::size_t c = 0; c < tracked; ++c) {
      const bool is_q = watches.tracked[c].state == i_q;
      (is_q ? out.q_high : out.theta_dot_high).push_back(hi[c]);
      (is_q ? out.q_low : out.theta_dot_low).push_back(lo[c]);
    }
  };
  auto tracked_of = [&](int watch) {
    for (std::size_t c = 0; c < tracked; ++c)
      if (watches.tracked[c].watch == watch) return static_cast<int>(c);
    return -1;
  };
  const bool continue_first_arc =
      first_arc != nullptr && first_arc->level == first && b[1] <= first_arc->horizon &&
      (b[1] <= first_arc->grid.t.back() ||
       (extend_first_arc(model, *first_arc, b[1]) && b[1] <= first_arc->grid.t.back()));

  Vector z = Vector::Zero(n * (count + 1));
  z.head(n) = model.initial_state();  // the sensitivities start at 0, the state at rest
  Vector xdot_before(n), xdot_after(n), final_rate = Vector::Zero(n);
  // ∂φ/∂τ_j at a point: (e_θ − e_q)ᵀ S_j, plus, where the point is the switch τ_own itself, the
  // derivative of φ along the arc that the later switch extends (phi_rate).
  auto phi_gradient = [&](const Vector& zz, int switches_before, int own, double phi_rate) {
    Vector g = Vector::Zero(count);
    for (int j = 0; j < switches_before; ++j)
      g[j] = zz[n * (j + 1) + i_theta] - zz[n * (j + 1) + i_q];
    if (own >= 0) g[own] = phi_rate;
    return g;
  };
  // Of extrema equal to rounding (a free undamped oscillation repeats its amplitude) the
  // earliest stays: a later one replaces it only if larger by more than that, so the choice
  // does not depend on how the arc was integrated.
  auto consider = [&](ArcPeak& peak, double t, const Vector& zz, const Vector& grad,
                      double d_final_time = 0.0, bool arc_start = false) {
    const double phi = zz[i_theta] - zz[i_q];
    if (arc_start || std::abs(phi) > peak.abs_phi * (1.0 + 1e-12)) {
      const double sign = phi >= 0.0 ? 1.0 : -1.0;
      peak.t = t;
      peak.abs_phi = std::abs(phi);
      peak.gradient = sign * grad;
      peak.d_final_time = sign * d_final_time;
    }
  };

  // The hit, once found (hitting only): its instant and the state with the sensitivities there.
  bool hit = false;
  int hit_arc = -1;  // the arc the hit ends
  double t_hit = 0.0;
  Vector hit_time_gradient = Vector::Zero(count);
  auto end_at_hit = [&](double t, const Vector& carried_state) {
    hit = true;
    t_hit = t;
    z.head(carried_state.size()) = carried_state;
  };

  Vector start_gradient = Vector::Zero(count);  // of φ at the current arc's start
  for (int k = 0; k <= switches; ++k) {
    const Vector u = level(k);
    ArcPeak peak;
    peak.gradient = Vector::Zero(count);
    consider(peak, b[k], z, start_gradient, 0.0, true);
    for (std::size_t c = 0; c < tracked; ++c) {
      high[c] = ArcExtreme{b[k], -kInf, Vector::Zero(count)};
      low[c] = ArcExtreme{b[k], kInf, Vector::Zero(count)};
      consider_state(c, b[k], z, start_state_gradient[c]);
    }
    const double h = b[k + 1] - b[k];
    double start = b[k];  // where this arc's simulation starts
    if (k == 0 && h > 0.0 && continue_first_arc) {
      // From the stored first arc's grid point at or before the switch (no sensitivities yet).
      const std::vector<double>& grid = first_arc->grid.t;
      const auto j = std::upper_bound(grid.begin(), grid.end(), b[1]) - grid.begin() - 1;
      start = grid[static_cast<std::size_t>(j)];
      z.head(n) = first_arc->grid.x.row(j).transpose();
      for (const sim::Crossing& c : first_arc->extrema) {
        if (c.t > start) continue;
        if (c.index == watches.hit) {
          end_at_hit(c.t, c.x);
          break;
        }
        if (const int t = tracked_of(c.index); t >= 0) {
          consider_state(static_cast<std::size_t>(t), c.t, c.x, Vector::Zero(count));
        } else {
          consider(peak, c.t, c.x, Vector::Zero(count));
        }
      }
    }
    const int carried_switches = std::min(k, count);
    if (!hit && b[k + 1] > start) {
      const auto control = sim::ControlSchedule::piecewise_constant({0.0, b[k + 1] - start}, {u});
      const int carried = n * (carried_switches + 1);
      const SensitivityDynamics<model::JointModel> aug(model, carried_switches);
      const sim::SimResult r = sim::simulate(aug, z.head(carried), control, o);
      if (!r.ok) {
        out.timed_out = r.timed_out;
        out.message = r.message;
        return out;
      }
      for (const sim::Crossing& c : r.watch_crossings) {
        if (c.index == watches.hit) {
          end_at_hit(start + c.t, c.x);
          break;
        }
        if (const int t = tracked_of(c.index); t >= 0) {
          const auto ct = static_cast<std::size_t>(t);
          consider_state(ct, start + c.t, c.x,
                         state_gradient(c.x, watches.tracked[ct].state, carried_switches, -1, 0.0));
        } else {
          consider(peak, start + c.t, c.x, phi_gradient(c.x, carried_switches, -1, 0.0));
        }
      }
      if (!hit) z.head(carried) = r.x_final;
    }
    const Vector x = z.head(n);
    if (hit) {
      // The motion ends at the hit, whose instant moves with the switches before it:
      // ∂t_h/∂τ_j = −∂a/∂τ_j / ȧ = −S_j,q / q̇, and φ at the hit moves by φ̇ ∂t_h/∂τ_j more.
      model.f(x, u, model.mode_at(x, u), final_rate);
      for (int j = 0; j < carried_switches; ++j)
        hit_time_gradient[j] = -z[n * (j + 1) + i_q] / final_rate[i_q];
      const double rate = final_rate[i_theta] - final_rate[i_q];
      consider(peak, t_hit, z,
               phi_gradient(z, carried_switches, -1, 0.0) + rate * hit_time_gradient);
      out.peaks.push_back(std::move(peak));
      // Its extremes over its start and extrema, not the hit itself (the approach to the
      // position ends there; q between the last extremum and the hit lies between the two,
      // θ̇ is at the hit, a point of the motion, as well).
      for (std::size_t c = 0; c < tracked; ++c)
        if (watches.tracked[c].state != i_q) {
          const Vector g = state_gradient(z, watches.tracked[c].state, carried_switches, -1, 0.0) +
                           final_rate[watches.tracked[c].state] * hit_time_gradient;
          consider_state(c, t_hit, z, g);
        }
      store_extremes(high, low);
      // The arcs the hit cut off: nothing to keep (the hit's values, gradient 0).
      hit_arc = k;
      std::vector<ArcExtreme> at_hit(tracked);
      for (std::size_t c = 0; c < tracked; ++c)
        at_hit[c] = ArcExtreme{t_hit, x[watches.tracked[c].state], Vector::Zero(count)};
      for (int later = k + 1; later <= switches; ++later) {
        out.peaks.push_back(ArcPeak{t_hit, 0.0, Vector::Zero(count), 0.0});
        store_extremes(at_hit, at_hit);
      }
      break;
    }
    if (k < switches) {
      // The switch at b[k+1]: moving it later extends this arc, so φ there moves with φ̇ of
      // this arc, and every later state shifts by S_k = f(x, u_k) − f(x, u_{k+1}).
      const Vector u_next = level(k + 1);
      model.f(x, u, model.mode_at(x, u), xdot_before);
      model.f(x, u_next, model.mode_at(x, u_next), xdot_after);
      const double rate = xdot_before[i_theta] - xdot_before[i_q];
      const Vector end_gradient =
          with_gradients ? phi_gradient(z, k, k, rate) : Vector::Zero(0).eval();
      consider(peak, b[k + 1], z, end_gradient);
      start_gradient = end_gradient;
      for (std::size_t c = 0; c < tracked; ++c) {
        const int i = watches.tracked[c].state;
        const Vector g =
            with_gradients ? state_gradient(z, i, k, k, xdot_before[i]) : Vector::Zero(0).eval();
        consider_state(c, b[k + 1], z, g);
        start_state_gradient[c] = g;
      }
      if (with_gradients) z.segment(n * (k + 1), n) = xdot_before - xdot_after;
    } else {
      // t_f itself: a later release extends the last arc.
      model.f(x, u, model.mode_at(x, u), xdot_before);
      final_rate = xdot_before;
      consider(peak, b[k + 1], z, phi_gradient(z, count, -1, 0.0),
               xdot_before[i_theta] - xdot_before[i_q]);
      // An extreme at t_f moves with it at the component's rate (a free release).
      for (std::size_t c = 0; c < tracked; ++c) {
        const int i = watches.tracked[c].state;
        consider_state(c, b[k + 1], z, state_gradient(z, i, count, -1, 0.0), xdot_before[i]);
      }
    }
    out.peaks.push_back(std::move(peak));
    store_extremes(high, low);
  }
  const Vector x_end = z.head(n);
  Vector grad_j(n);  // ∂J/∂x at the end
  if (!hitting) {
    // J(x(t_f)) and its gradients through ∂J/∂x: ∂J/∂τ_j = ∇Jᵀ S_j, ∂J/∂t_f = ∇Jᵀ f(t_f).
    out.q_dot = ocp::terminal_value(objective, model, x_end, &grad_j);
    out.d_final_time = grad_j.dot(final_rate);
  } else if (hit || ocp::hit_margin(objective, model, x_end) >= 0.0) {
    if (!hit) {
      // At the position at t_f without a located zero (it lies on the end): a hit at t_f.
      t_hit = t_f;
      for (int j = 0; j < count; ++j)
        hit_time_gradient[j] = -z[n * (j + 1) + i_q] / final_rate[i_q];
    }
    out.hit = true;
    out.hit_time = t_hit;
    out.hit_time_gradient = hit_time_gradient;
    out.q_dot = ocp::terminal_value(objective, model, x_end);
    grad_j = ocp::end_gradient(objective, model, x_end, final_rate);
  } else {
    // A miss: J = s q̇ − ω d and t_h = t_f + d / (ω reach), both continuous where the hit leaves.
    const double a = ocp::hit_margin(objective, model, x_end);
    const double s = ocp::approach_sign(objective, model);  // ∂a/∂q
    const double omega = hit_frequency(model, t_f);
    out.shortfall = -a;
    out.q_dot = ocp::terminal_value(objective, model, x_end, &grad_j) + omega * a;
    grad_j[i_q] += omega * s;
    out.hit_time = t_f - a / (omega * reach);
    out.hit_time_gradient.resize(count);
    for (int j = 0; j < count; ++j)
      out.hit_time_gradient[j] = -s * z[n * (j + 1) + i_q] / (omega * reach);
  }
  if (hitting) {
    // How close each arc comes to the position before the hit: a = s (q − position) of its
    // extreme toward it; the arcs the hit cut off are out of it.
    const double s = ocp::approach_sign(objective, model);
    const std::vector<ArcExtreme>& toward = s > 0.0 ? out.q_high : out.q_low;
    for (std::size_t k = 0; k < toward.size(); ++k) {
      const bool cut_off = hit_arc >= 0 && static_cast<int>(k) > hit_arc;
      out.approach.push_back(cut_off ? ArcExtreme{t_hit, -reach, Vector::Zero(count)}
                                     : ArcExtreme{toward[k].t,
                                                  s * (toward[k].value - objective.position),
                                                  s * toward[k].gradient});
    }
  }
  out.gradient.resize(count);
  for (int j = 0; j < count; ++j) out.gradient[j] = grad_j.dot(z.segment(n * (j + 1), n));
  out.ok = std::isfinite(out.q_dot) && out.gradient.allFinite() &&
           (!hitting || (std::isfinite(out.hit_time) && out.hit_time_gradient.allFinite()));
  if (!out.ok) out.message = "non-finite value or gradient";
  return out;
}

Vector costate_gradient(const model::JointModel& model, const std::vector<double>& tau,
                        sim::Level first, double u_min, double u_max, double t_f,
                        const sim::SimOptions& options, int samples_per_arc) {
  const int n = model.state_dim();
  std::vector<double> b{0.0};
  for (double t : tau) b.push_back(t);
  b.push_back(t_f);
  auto level = [&](int k) {
    const bool upper = (first == sim::Level::upper) == (k % 2 == 0);
    return level_input(model, upper ? u_max : u_min);
  };
  // Each arc on its own grid, so every switch is a sample; rows are concatenated (a switch
  // appears twice, with the inputs before and after it; the zero-length step between is exact).
  sim::Trajectory all;
  std::vector<int> switch_row;
  Vector x = model.initial_state();
  std::vector<sim::Trajectory> arcs;
  int rows = 0;
  for (std::size_t k = 0; k + 1 < b.size(); ++k) {
    sim::SimOptions o = options;
    o.samples = samples_per_arc;
    const auto control = sim::ControlSchedule::piecewise_constant({0.0, b[k + 1] - b[k]},
                                                                  {level(static_cast<int>(k))});
    const sim::SimResult r = sim::simulate(model, x, control, o);
    if (!r.ok) return Vector::Constant(static_cast<Eigen::Index>(tau.size()), std::nan(""));
    // The model's kinks (torque saturation) become samples too: a Magnus step across one would
    // use one branch's Jacobian for both sides, an O(h·K_P/B) error.
    sim::Trajectory arc;
    const auto& g = r.trajectory;
    arc.x.resize(g.size() + static_cast<Eigen::Index>(r.events.size()), n);
    arc.u.resize(arc.x.rows(), model.input_dim());
    std::size_t e = 0;
    int out_row = 0;
    auto push = [&](double t, const Vector& xs, const Eigen::RowVectorXd& us) {
      arc.t.push_back(t + b[k]);
      arc.x.row(out_row) = xs.transpose();
      arc.u.row(out_row) = us;
      ++out_row;
    };
    for (int j = 0; j < g.size(); ++j) {
      for (; e < r.events.size() && r.events[e].t < g.t[static_cast<std::size_t>(j)]; ++e)
        push(r.events[e].t, r.events[e].x, g.u.row(j));
      push(g.t[static_cast<std::size_t>(j)], g.x.row(j).transpose(), g.u.row(j));
    }
    arc.x.conservativeResize(out_row, n);
    arc.u.conservativeResize(out_row, model.input_dim());
    rows += out_row;
    arcs.push_back(std::move(arc));
    x = r.x_final;
  }
  all.t.reserve(static_cast<std::size_t>(rows));
  all.x.resize(rows, n);
  all.u.resize(rows, model.input_dim());
  int row = 0;
  for (const sim::Trajectory& a : arcs) {
    for (int j = 0; j < a.size(); ++j, ++row) {
      all.t.push_back(a.t[static_cast<std::size_t>(j)]);
      all.x.row(row) = a.x.row(j);
      all.u.row(row) = a.u.row(j);
    }
    switch_row.push_back(row - 1);  // the last row of each arc is the switch (or t_f)
  }
  Vector c = Vector::Zero(n);
  c[model.q_dot_index()] = 1.0;
  const Matrix lambda = pmp::costates_along(model, all, 0, rows - 1, c);
  Vector g(static_cast<Eigen::Index>(tau.size()));
  Vector f_before(n), f_after(n);
  for (std::size_t j = 0; j < tau.size(); ++j) {
    const int r = switch_row[j];
    const Vector xs = all.x.row(r).transpose();
    const Vector ub = level(static_cast<int>(j)), ua = level(static_cast<int>(j) + 1);
    model.f(xs, ub, model.mode_at(xs, ub), f_before);
    model.f(xs, ua, model.mode_at(xs, ua), f_after);
    g[static_cast<Eigen::Index>(j)] = lambda.row(r).dot(f_before - f_after);
  }
  return g;
}

}  // namespace vsaopt::sto
