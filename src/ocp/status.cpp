#include "vsaopt/ocp/status.hpp"

#include "enum_names.hpp"

namespace vsaopt::ocp {
namespace {
constexpr detail::EnumNames<Status, 8> kNames{{
    {Status::optimal, "optimal"},
    {Status::converged, "converged"},
    {Status::suboptimal, "suboptimal"},
    {Status::max_iterations, "max_iterations"},
    {Status::time_limit, "time_limit"},
    {Status::infeasible, "infeasible"},
    {Status::singular, "singular"},
    {Status::failed, "failed"},
}};
}  // namespace

std::string_view to_string(Status status) { return detail::name_of(kNames, status, "failed"); }

bool answered(Status status) {
  return status == Status::optimal || status == Status::converged || status == Status::suboptimal;
}

std::optional<Status> status_from_string(std::string_view text) {
  return detail::value_of(kNames, text);
}

}  // namespace vsaopt::ocp
