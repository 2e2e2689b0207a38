#include "vsaopt/ocp/problem.hpp"

#include <array>
#include <utility>

namespace vsaopt::ocp {
namespace {
constexpr std::array<std::pair<SolverMethod, std::string_view>, 5> kMethods{{
    {SolverMethod::automatic, "auto"},
    {SolverMethod::pmp, "pmp"},
    {SolverMethod::switching_time, "switching_time"},
    {SolverMethod::nelder_mead, "nelder_mead"},
    {SolverMethod::collocation, "collocation"},
}};
}  // namespace

std::string_view to_string(SolverMethod method) {
  for (const auto& [m, name] : kMethods)
    if (m == method) return name;
  return "auto";
}

std::optional<SolverMethod> solver_method_from_string(std::string_view text) {
  for (const auto& [m, name] : kMethods)
    if (name == text) return m;
  return std::nullopt;
}

}  // namespace vsaopt::ocp
