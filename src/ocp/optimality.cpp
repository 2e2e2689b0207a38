#include "vsaopt/ocp/optimality.hpp"

#include "enum_names.hpp"

namespace vsaopt::ocp {
namespace {
constexpr detail::EnumNames<Verdict, 4> kNames{{
    {Verdict::not_checked, "not_checked"},
    {Verdict::pmp_consistent, "pmp_consistent"},
    {Verdict::local_only, "local_only"},
    {Verdict::inconsistent, "inconsistent"},
}};
}  // namespace

std::string_view to_string(Verdict verdict) {
  return detail::name_of(kNames, verdict, "not_checked");
}

}  // namespace vsaopt::ocp
