#include "vsaopt/pmp/closed_forms.hpp"

#include <cmath>
#include <complex>

namespace vsaopt::pmp {

double case_b_lambda2(const model::JointParams& joint, double t, double t_f) {
  const double B = joint.motor.inertia, KP = joint.motor.kp, KJ = joint.spring.stiffness;
  const double M = joint.link_inertia;
  const double w = std::sqrt(KJ / M);
  const double tau = t - t_f;
  return (B * B * KJ * std::exp(KP * tau / B) - B * B * KJ * std::cos(w * tau) -
          B * KP * std::sin(w * tau) * std::sqrt(KJ * M)) /
         (KP * KP * M + KJ * B * B);
}

namespace {

double case_c(const model::JointParams& joint, double t, double t_f, bool as_printed) {
  using C = std::complex<double>;
  const double B = joint.motor.inertia, KP = joint.motor.kp, KD = joint.motor.kd;
  const double KJ = joint.spring.stiffness, M = joint.link_inertia;
  const double w = std::sqrt(KJ / M);
  const double tau = t - t_f;
  const double X1 = KJ * KD * KD * M + KJ * KJ * B * B - 2 * KJ * B * KP * M + KP * KP * M * M;
  const C X2 = std::sqrt(C(KD * KD - 4 * KP * B));
  const C X3 = 0.5 * KJ * B * (-2 * KJ * B * KP + 2 * KP * KP * M + KJ * KD * X2 + KJ * KD * KD);
  const C X4 = 0.5 * KJ * B * (2 * KJ * B * KP - 2 * KP * KP * M + KJ * KD * X2 - KJ * KD * KD);
  const C value =
      -KD * KJ * KJ * B / X1 * std::cos(w * tau) +
      (KJ * B * KP - KJ * KD * KD - KP * KP * M) * std::sqrt(KJ * M) / X1 * std::sin(w * tau) +
      (as_printed ? X4 : X3) / (X1 * X2) * std::exp(tau * (X2 + KD) / (2 * B)) +
      (as_printed ? X3 : X4) / (X1 * X2) * std::exp(tau * (-X2 + KD) / (2 * B));
  return value.real();
}

}  // namespace

double case_c_switching(const model::JointParams& joint, double t, double t_f) {
  return case_c(joint, t, t_f, false);
}

double case_c_switching_as_printed(const model::JointParams& joint, double t, double t_f) {
  return case_c(joint, t, t_f, true);
}

}  // namespace vsaopt::pmp
