#pragma once
/// @file
/// An optimal control problem: maximize q̇(t_f) (eq. 4) of a joint under bounded inputs.

#include <optional>
#include <string>
#include <vector>

#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/ocp/objective.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt::ocp {

enum class SolverMethod { automatic, pmp, switching_time, nelder_mead, collocation };

std::string_view to_string(SolverMethod method);
std::optional<SolverMethod> solver_method_from_string(std::string_view text);

/// The solver of collocation's NLP: the project's interior-point solver (nlp/), IPOPT, or
/// (automatic, the default) the internal one where the NLP is a QP and IPOPT elsewhere
/// (docs/theory.md §11 says why).
enum class NlpSolver { automatic, internal, ipopt };

struct SolverSettings {
  SolverMethod method = SolverMethod::automatic;
  std::optional<int> switches;  ///< nullopt = auto
  /// Switching-time methods: only commands that start on this level (nullopt = auto: both).
  std::optional<sim::Level> first_level;
  // Collocation only (nullopt = the solver's default):
  std::optional<int> intervals;    ///< of the first, uniform mesh
  std::optional<int> refinements;  ///< rounds of mesh refinement near switches
  std::optional<NlpSolver> nlp;    ///< `solver.nlp` (nullopt = collocation's default)
  bool verbose = false;            ///< let the NLP solver print its iteration log
  /// The wall-clock budget of one solve [s], every method and loop included (issue 20): a run
  /// that reaches it returns status `time_limit` with the best point found so far.
  double max_time = kDefaultMaxTime;

#if defined(__SANITIZE_ADDRESS__)
  /// A sanitizer build does the same work ~20 times slower (docs/reliability.md, "Budgets"):
  /// its default budget is as much longer, so that what fits in 60 s in release fits there.
  static constexpr double kDefaultMaxTime = 20 * 60.0;
#else
  static constexpr double kDefaultMaxTime = 60.0;
#endif
  /// The largest budget a file may ask for (11.6 days): a budget must be finite.
  static constexpr double kLongestMaxTime = 1e6;
};

struct Problem {
  std::string name;    ///< echoed in outputs
  std::string source;  ///< the file it came from, for messages
  model::JointParams joint;
  model::Range motor_velocity;  ///< bounds on u = θ̇_d [rad/s]
  double final_time = 0.0;      ///< t_f [s]; with a range, its upper end
  /// If set, t_f is free within this range (the best release instant); methods that cannot
  /// optimize it use `final_time` (= the upper end).
  std::optional<model::Range> final_time_range;
  Objective objective;  ///< what the motion maximizes (default q̇(t_f), eq. 4)
  SolverSettings solver;
  sim::SimOptions simulation;  ///< tolerances, output grid

  model::JointModel model() const { return model::JointModel(joint); }
  /// Bounds of every input, in the model's input order: the motor velocity, and the stiffness
  /// variable if the spring is adjustable.
  std::vector<model::Range> input_bounds() const;
};

}  // namespace vsaopt::ocp
