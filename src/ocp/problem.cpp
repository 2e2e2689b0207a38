#include "vsaopt/ocp/problem.hpp"

#include "enum_names.hpp"

namespace vsaopt::ocp {
namespace {
constexpr detail::EnumNames<SolverMethod, 5> kMethods{{
    {SolverMethod::automatic, "auto"},
    {SolverMethod::pmp, "pmp"},
    {SolverMethod::switching_time, "switching_time"},
    {SolverMethod::nelder_mead, "nelder_mead"},
    {SolverMethod::collocation, "collocation"},
}};
}  // namespace

std::string_view to_string(SolverMethod method) {
  return detail::name_of(kMethods, method, "auto");
}

std::optional<SolverMethod> solver_method_from_string(std::string_view text) {
  return detail::value_of(kMethods, text);
}

std::vector<model::Range> Problem::input_bounds() const {
  std::vector<model::Range> b{motor_velocity};
  if (joint.spring.adjustable) b.push_back(*joint.spring.adjustable);
  return b;
}

}  // namespace vsaopt::ocp
