// libFuzzer target for the problem loaders. Their contract: any text either becomes a Problem
// (or an ArmProblem) or raises io::InputError. Anything else — another exception, a crash, a
// sanitizer report, a hang — is a bug that libFuzzer reports.

#include <cstddef>
#include <cstdint>
#include <string>

#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/io/outputs.hpp"
#include "vsaopt/io/problem_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // load_problem refuses larger files before parsing; parse_problem is what it then calls.
  if (size > vsaopt::io::kMaxProblemFileBytes) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // As `vsaopt check` reads it: a multi-joint arm (robot:) or a single joint. URDF paths start
    // in examples/ (run-fuzz.sh runs from the repository's root), so the seeds' URDF is read.
    if (vsaopt::io::describes_arm(text)) {
      const vsaopt::ocp::ArmProblem arm =
          vsaopt::io::parse_arm_problem(text, "fuzz.yaml", "examples");
      (void)vsaopt::io::arm_problem_report(arm);
      return 0;
    }
    const vsaopt::ocp::Problem problem = vsaopt::io::parse_problem(text, "fuzz.yaml");
    (void)vsaopt::io::problem_report(problem);  // a valid problem must also print
  } catch (const vsaopt::io::InputError&) {
  }
  return 0;
}
