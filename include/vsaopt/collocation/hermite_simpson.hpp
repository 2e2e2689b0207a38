#pragma once
/// @file
/// Hermite–Simpson transcription (separated form) of a link-velocity problem into an `Nlp`: a
/// single joint's or an arm's, described by a `Transcription` (transcription.hpp).
///
/// Points j = 0 … 2N on the mesh: nodes at even j, interval midpoints at odd j; each carries the
/// state x_j and the input u_j (motor velocity, and the stiffness if it is an input). Per
/// interval k with nodes a, b, midpoint m and h_k = t_f w_k:
///
///   Simpson:  x_b − x_a − h_k/6 (f_a + 4 f_m + f_b) = 0
///   Hermite:  x_m − (x_a + x_b)/2 − h_k/8 (f_a − f_b) = 0
///
/// plus |φ_j| ≤ φ_max(s_j) at every point for every deflection row (eq. 14, 44) and, for piecewise
/// models, the branch of each point held fixed with its event signs imposed (so the torque clip
/// (38) is exact, see docs/theory.md §9). Objective: minimize −J(x(t_f)) (q̇(t_f), eq. 4, or a tip
/// speed) plus ρ Σ_j |Δu_j / range|², a smoothing term far below the objective's scale that picks,
/// among the many commands that are equally good where the costates vanish, a smooth one (theory.md
/// §9). With a t_f range, t_f is the last variable.

#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "vsaopt/collocation/joint_transcription.hpp"
#include "vsaopt/collocation/mesh.hpp"
#include "vsaopt/collocation/nlp.hpp"
#include "vsaopt/collocation/transcription.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/sim/trajectory.hpp"

namespace vsaopt::collocation {

/// The branch of every point of a mesh with N intervals (2N + 1 points) at rest: x = x(0), the
/// rest input (motor command 0 or its nearest bound, stiffness at its preset) — collocation's
/// first NLP.
std::vector<model::Mode> rest_modes(const Transcription& problem, int intervals);
/// The same for a single joint.
std::vector<model::Mode> rest_modes(const ocp::Problem& problem, const model::JointModel& model,
                                    int intervals);

class HermiteSimpson final : public Nlp {
 public:
  /// `modes` holds the branch of every point (2N + 1 entries); `smoothing` is ρ.
  HermiteSimpson(std::shared_ptr<const Transcription> problem, Mesh mesh,
                 std::vector<model::Mode> modes, double smoothing = 0.0);
  /// A single joint's problem (JointTranscription); `problem` and `model` must outlive it.
  HermiteSimpson(const ocp::Problem& problem, const model::JointModel& model, Mesh mesh,
                 std::vector<model::Mode> modes, double smoothing = 0.0,
                 StateBoundMargin margin = {});

  int variable_count() const override;
  int constraint_count() const override { return rows_; }
  void variable_bounds(Vector& lo, Vector& hi) const override;
  void constraint_bounds(Vector& lo, Vector& hi) const override;
  double objective(const Vector& z) const override;
  void objective_gradient(const Vector& z, Vector& gradient) const override;
  void constraints(const Vector& z, Vector& g) const override;
  const std::vector<SparseEntry>& jacobian_structure() const override { return jacobian_; }
  void jacobian_values(const Vector& z, double* values) const override;
  /// Exact Hessian: zero for linear models at fixed t_f; otherwise ∇²f by central differences of
  /// the model's analytic Jacobians, point by point (docs/theory.md §9 says why not L-BFGS), in
  /// only the directions [f_x f_u] changes along and with only the entries that can be non-zero.
  bool has_hessian() const override { return true; }
  /// A model affine on each (fixed) branch at fixed t_f, and a constant deflection limit:
  /// linear defects, path and event rows, and the quadratic smoothing term.
  bool is_quadratic() const override { return quadratic_; }
  const std::vector<SparseEntry>& hessian_structure() const override { return hessian_; }
  void hessian_values(const Vector& z, double objective_factor, const Vector& multipliers,
                      double* values) const override;

  // --- layout and decoding ---
  const Transcription& problem() const { return *problem_; }
  const Mesh& mesh() const { return mesh_; }
  const std::vector<model::Mode>& modes() const { return modes_; }
  /// The deflection rows this NLP was built with (the transcription's at construction).
  const std::vector<DeflectionRow>& deflection_rows() const { return deflection_rows_; }
  int points() const { return points_; }
  int x_index(int point, int i) const { return point * stride_ + i; }
  int u_index(int point, int j) const { return point * stride_ + n_ + j; }
  /// Index of t_f among the variables, or −1 when t_f is fixed.
  int final_time_index() const { return free_final_time_ ? points_ * stride_ : -1; }
  double final_time(const Vector& z) const;
  /// The objective J at the last point (q̇(t_f) unless the problem says otherwise), without the
  /// smoothing term.
  double final_objective(const Vector& z) const;

  /// x, u on the points, at their times.
  sim::Trajectory trajectory(const Vector& z) const;
  /// Costate estimates λ(t_j) (row j) from the Simpson-defect multipliers: μ_k ≈ λ(t_{k+½})
  /// (theory.md §9), interpolated to the nodes and extrapolated to the ends.
  model::Matrix costates(const Vector& multipliers) const;
  /// Per interval: an estimate of the local error of the collocated motion — the residual
  /// ẋ − f(x, u) of the interval's cubic state interpolant (through x_a, f_a, x_b, f_b; the
  /// Hermite defect puts x_m on it) and quadratic input at a quarter and three quarters of the
  /// interval, times its length, each state relative to 1 + its largest |x| along the motion
  /// (Betts, "Practical Methods for Optimal Control", 2nd ed., §4.7). The defects vanish at the
  /// points; between them this is what a simulation of the command would drift by.
  std::vector<double> interval_errors(const Vector& z) const;
  /// ∂H/∂u_i = λᵀ ∂f/∂u_i at every point (row j, column i).
  model::Matrix switching_functions(const Vector& z, const model::Matrix& costates) const;
  /// The branches after a solve: a point whose event constraint is active with a non-zero
  /// multiplier (the optimizer pushes against its branch) moves to the neighbouring branch.
  std::vector<model::Mode> updated_modes(const Vector& z, const Vector& multipliers) const;

  /// The all-at-rest starting point: x = x(0), the rest input at every point, t_f at the top of
  /// its range.
  Vector rest_guess() const;

 private:
  struct EventRow {
    int point;
    int event;
    int sign;
  };
  using Pattern = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;
  /// Per distinct branch: the directions of a point's (x, u) along which [f_x f_u] changes —
  /// the only ones whose Hessian columns need differencing (a PD motor's velocity and command,
  /// for one, enter f linearly) — and the lower-triangle entries (row ≥ col) its Hessian block
  /// can have.
  struct Curvature {
    std::vector<int> directions;
    std::vector<int> column_of;  ///< per entry of (x, u): its place in `directions`, or −1
    std::vector<SparseEntry> entries;
  };
  void find_derivative_patterns();
  Curvature find_curvature(const model::Mode& mode, std::mt19937& rng) const;
  const Pattern& pattern_of(int point) const {
    return patterns_[static_cast<std::size_t>(pattern_index_[static_cast<std::size_t>(point)])];
  }
  const Curvature& curvature_of(int point) const {
    return curvatures_[static_cast<std::size_t>(pattern_index_[static_cast<std::size_t>(point)])];
  }
  /// The stiffness variable of a deflection row at point p.
  double stiffness_of(const DeflectionRow& row, const Vector& z, int p) const {
    return row.stiffness_input >= 0 ? z[u_index(p, row.stiffness_input)] : row.stiffness;
  }
  void point_derivatives(const Vector& z, int p, model::VectorRef f, model::MatrixRef fx,
                         model::MatrixRef fu) const;
  template <class Emit>
  void walk_jacobian(const Vector* z, Emit&& emit) const;

  std::shared_ptr<const Transcription> problem_;
  const model::Dynamics& model_;
  Mesh mesh_;
  std::vector<model::Mode> modes_;
  std::vector<double> tau_;
  int n_, m_, stride_, points_;
  bool free_final_time_;
  double final_time_;
  model::Range final_time_range_{};
  model::Vector u_lo_, u_hi_;
  model::Vector initial_;  ///< x(0): at rest
  std::vector<DeflectionRow> deflection_rows_;
  /// The state bounds of every point (columns), read from the transcription when built: a
  /// later change of its margins is the next NLP's.
  model::Matrix state_lo_, state_hi_;
  std::vector<int> curvature_states_;  ///< of the terminal objective
  bool linear_;
  bool quadratic_;
  double smoothing_;
  std::vector<EventRow> event_rows_;
  int rows_ = 0, path_row0_ = 0, event_row0_ = 0;
  std::vector<SparseEntry> jacobian_, hessian_;
  // Non-zero pattern of [f_x f_u] per distinct branch, and each point's entry.
  std::vector<model::Mode> pattern_modes_;
  std::vector<Pattern> patterns_;
  std::vector<Curvature> curvatures_;  ///< parallel to patterns_
  std::vector<int> pattern_index_;
};

}  // namespace vsaopt::collocation
