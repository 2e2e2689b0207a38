#include "vsaopt/version.hpp"

#include "vsaopt/build_info.hpp"

namespace vsaopt {

std::string version() { return build_info::version; }
std::string commit() { return build_info::commit; }

}  // namespace vsaopt
