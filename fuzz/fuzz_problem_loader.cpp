// libFuzzer target for the problem loader. The loader's contract: any text either becomes a
// Problem or raises io::InputError. Anything else — another exception, a crash, a sanitizer
// report, a hang — is a bug that libFuzzer reports.

#include <cstddef>
#include <cstdint>
#include <string>

#include "vsaopt/io/outputs.hpp"
#include "vsaopt/io/problem_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // load_problem refuses larger files before parsing; parse_problem is what it then calls.
  if (size > vsaopt::io::kMaxProblemFileBytes) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const vsaopt::ocp::Problem problem = vsaopt::io::parse_problem(text, "fuzz.yaml");
    (void)vsaopt::io::problem_report(problem);  // a valid problem must also print
  } catch (const vsaopt::io::InputError&) {
  }
  return 0;
}
