#pragma once
/// @file
/// Which vsaopt this is: for `--version`, reports and the Python module's `__version__`.

#include <string>

namespace vsaopt {

/// The release, "0.1.0".
std::string version();
/// The git commit the library was built from ("unknown" outside a checkout).
std::string commit();

}  // namespace vsaopt
