#pragma once
// Private to src/sto: a model's state together with its forward sensitivities, as one system
// the simulator integrates (the single joint's switch times in sensitivity.cpp, the arm's in
// arm_sensitivity.cpp).

#include <string>
#include <utility>
#include <vector>

#include "vsaopt/model/dynamics.hpp"

namespace vsaopt::sto {

/// z = [x; S_0; …; S_{N−1}] with ż = [f(x, u); (∂f/∂x) S_j]. Its Jacobian is block-diagonal in
/// ∂f/∂x: exact for linear models (so the exact propagator applies), and for nonlinear ones it
/// omits ∂²f/∂x² S — enough for CVODES' Newton iteration, which only needs an approximation.
/// `Model` is the concrete model (a final class: its calls are direct); one with
/// f_and_state_derivatives (model::JointModel) gives (∂f/∂x) S without forming ∂f/∂x.
/// `sources` add input columns: Ṡ_j = (∂f/∂x) S_j + ∂f/∂u_i for each pair (j, i), the
/// sensitivity to a constant input level u_i held over the simulated span (arm_shooting.cpp).
template <typename Model>
class SensitivityDynamics final : public model::Dynamics {
 public:
  SensitivityDynamics(const Model& base, int count, std::vector<std::pair<int, int>> sources = {})
      : base_(base),
        n_(base.state_dim()),
        count_(count),
        sources_(std::move(sources)),
        fx_(n_, n_),
        fu_(n_, base.input_dim()) {
    std::vector<std::string> names = base.layout().names();
    for (int j = 0; j < count; ++j)
      for (const std::string& s : base.layout().names()) {
        std::string name = "S";
        name.append(std::to_string(j)).append("_").append(s);
        names.push_back(std::move(name));
      }
    layout_ = model::StateLayout(std::move(names));
  }

  const model::StateLayout& layout() const override { return layout_; }
  int input_dim() const override { return base_.input_dim(); }
  /// With source columns ∂f/∂u enters the sensitivities: not the block-diagonal linear system
  /// the exact propagator would integrate.
  bool is_linear() const override { return base_.is_linear() && sources_.empty(); }

  void f(const model::ConstVectorRef& z, const model::ConstVectorRef& u, const model::Mode& mode,
         model::VectorRef zdot) const override {
    if (count_ == 0) {
      base_.f(z.head(n_), u, mode, zdot.head(n_));
      return;
    }
    const Eigen::Map<const model::Matrix> s(z.data() + n_, n_, count_);
    Eigen::Map<model::Matrix> s_dot(zdot.data() + n_, n_, count_);
    if constexpr (requires { &Model::f_and_state_derivatives; }) {
      if (sources_.empty()) {
        base_.f_and_state_derivatives(z.head(n_), u, mode, s, zdot.head(n_), s_dot);
        return;
      }
    }
    base_.f_and_jacobians(z.head(n_), u, mode, zdot.head(n_), fx_, fu_);
    s_dot.noalias() = fx_ * s;
    for (const auto& [column, input] : sources_) s_dot.col(column) += fu_.col(input);
  }
  void jacobians(const model::ConstVectorRef& z, const model::ConstVectorRef& u,
                 const model::Mode& mode, model::MatrixRef fx, model::MatrixRef fu) const override {
    fx.setZero();
    fu.setZero();
    base_.jacobians(z.head(n_), u, mode, fx_, fu_);
    for (int j = 0; j <= count_; ++j) fx.block(n_ * j, n_ * j, n_, n_) = fx_;
    fu.topRows(n_) = fu_;
  }
  int event_count() const override { return base_.event_count(); }
  void events(const model::ConstVectorRef& z, const model::ConstVectorRef& u,
              const model::Mode& mode, model::VectorRef g) const override {
    base_.events(z.head(n_), u, mode, g);
  }
  model::Mode mode_at(const model::ConstVectorRef& z,
                      const model::ConstVectorRef& u) const override {
    return base_.mode_at(z.head(n_), u);
  }
  void on_event(int i, int direction, model::Mode& mode) const override {
    base_.on_event(i, direction, mode);
  }

 private:
  const Model& base_;
  int n_, count_;
  std::vector<std::pair<int, int>> sources_;
  model::StateLayout layout_;
  mutable model::Matrix fx_, fu_;  // scratch, sized once
};

}  // namespace vsaopt::sto
