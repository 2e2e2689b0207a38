#pragma once
// Private to src/sto: one local switching-time search from one start, what the global phase in
// switching_time.cpp runs for every start it collects.

#include <vector>

#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/pmp/certificate.hpp"
#include "vsaopt/sto/starts.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt::sto {

/// One search's answer, as the search itself evaluated it (at its tolerance): enough to rank
/// starts. Only the winner is simulated again at the problem's tolerance (finish()).
struct Candidate {
  sim::Level first = sim::Level::upper;
  std::vector<double> switch_times;  ///< distinct, inside (0, end), in the search's frame [s]
  double end = 0.0;     ///< where the command ends in that frame (hitting: the hit) [s]
  bool rested = false;  ///< searched with a rest first: end < t_f is a rest
  double value = -std::numeric_limits<double>::infinity();   ///< q̇(end) [rad/s]
  double excess = -std::numeric_limits<double>::infinity();  ///< max |φ| − φ_max [rad]
  ocp::Status status = ocp::Status::failed;
  std::string message;
  int evaluations = 0;
};

struct LocalResult {
  ocp::Solution solution;               ///< re-simulated at the problem's tolerance
  std::vector<pmp::LimitTouch> active;  ///< the limits the answer touches, with multipliers
  double kkt_residual = std::numeric_limits<double>::quiet_NaN();  ///< [rad/s²]
};

/// SLSQP (or Nelder–Mead) over the switch times of `start` (and t_f when it is free), from its
/// times. A start that ends before a fixed t_f (rests()) is searched with its end free in
/// (0, t_f]. Switches pushed onto 0 or the end vanish, coinciding ones cancel.
Candidate search_from(const ocp::Problem& problem, const model::JointModel& model,
                      const Start& start, const StoOptions& options);

/// Whether `start` rests at u = 0 first: t_f fixed and the start ends before it (not for a
/// hit, which ends where it ends).
bool rests(const ocp::Problem& problem, const Start& start);

/// Hitting: evaluations simulate on to this multiple of the horizon, so that the hit-time
/// constraint t_h ≤ horizon stays smooth where a hit moves past the horizon.
constexpr double kHitCap = 1.25;

/// Hitting: every arc's approach keeps this share of |position − q(0)| short of the position. A
/// touch of the position is the hit (at low speed), so the best command that hits later lies on
/// the edge of this constraint; the clearance keeps the answer on the right side of it when it
/// is simulated again at the problem's tolerance (1e-6: ~1e3 times that simulation's error).
constexpr double kHitClearance = 1e-6;
/// The clearance [rad].
double hit_clearance(const ocp::Problem& problem, const model::JointModel& model);

/// Hitting: ω |position − q(0)| [rad/s], the rate that turns a hit late by Δt into an excess of
/// the ranking (rad).
double hit_scale(const ocp::Problem& problem, const model::JointModel& model);

/// The candidate as an answer: re-simulated on the problem's grid at its tolerance (with the
/// rest first, Solution::rest_until, where it ends before a fixed t_f), status `infeasible` if it
/// exceeds the limit, and the multipliers and KKT residual from one evaluation with gradients.
LocalResult finish(const ocp::Problem& problem, const model::JointModel& model,
                   const Candidate& candidate, const StoOptions& options);

/// A candidate worth ranking by value: its search converged or stopped at a limit (iterations,
/// time) at a point within `tolerance` of the deflection limit.
bool usable_within(const Candidate& c, double tolerance);

/// a is the better candidate: usable before not, then the higher value (or, both unusable, the
/// smaller excess).
bool better(const Candidate& a, const Candidate& b, double tolerance);

}  // namespace vsaopt::sto
