#include "vsaopt/ocp/status.hpp"

#include <array>
#include <utility>

namespace vsaopt::ocp {
namespace {
constexpr std::array<std::pair<Status, std::string_view>, 6> kNames{{
    {Status::optimal, "optimal"},
    {Status::converged, "converged"},
    {Status::max_iterations, "max_iterations"},
    {Status::infeasible, "infeasible"},
    {Status::singular, "singular"},
    {Status::failed, "failed"},
}};
}  // namespace

std::string_view to_string(Status status) {
  for (const auto& [s, name] : kNames)
    if (s == status) return name;
  return "failed";
}

std::optional<Status> status_from_string(std::string_view text) {
  for (const auto& [s, name] : kNames)
    if (name == text) return s;
  return std::nullopt;
}

}  // namespace vsaopt::ocp
