#pragma once
// Running the vsaopt executable from a test: exit status, stdout and stderr.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace vsaopt::testing {

struct CliRun {
  int status = -1;
  std::string out;
  std::string err;
};

/// Runs `vsaopt ARGS` with standard input from `stdin_file`.
inline CliRun run(const std::string& args, const std::string& stdin_file = "/dev/null") {
  // One stderr file per test: ctest runs the tests of this file in parallel processes.
  const std::string err_file = ::testing::TempDir() + "/vsaopt_cli_stderr_" +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name() +
                               ".txt";
  const std::string cmd =
      std::string(VSAOPT_CLI) + " " + args + " 2>" + err_file + " <" + stdin_file;
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream e(err_file);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

}  // namespace vsaopt::testing
