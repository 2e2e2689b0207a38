// The hostile-input corpus (tests/bad_inputs/): every file gets exit status 2, one line on
// stderr naming the file (and line, and key where there is one) with the expected fragment,
// nothing on stdout, nothing written — from every command that reads a problem file.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = VSAOPT_SOURCE_DIR "/tests/bad_inputs";

struct Expectation {
  std::string file, fragment;
};

std::vector<Expectation> expectations() {
  std::ifstream in(kCorpus / "expected.tsv");
  std::vector<Expectation> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    out.push_back({line.substr(0, tab), line.substr(tab + 1)});
  }
  return out;
}

struct Result {
  int status;
  std::string out, err;
};

Result run(const std::string& args, const std::string& tag) {
  const std::string err_file = ::testing::TempDir() + "/bad_inputs_" + tag + ".err";
  FILE* pipe =
      popen((std::string(VSAOPT_CLI) + " " + args + " 2>" + err_file + " </dev/null").c_str(), "r");
  Result r{};
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) r.out.append(buf, n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1000 - WTERMSIG(raw);
  std::stringstream ss;
  ss << std::ifstream(err_file).rdbuf();
  r.err = ss.str();
  return r;
}

TEST(BadInputs, CorpusAndExpectationsMatch) {
  std::set<std::string> listed, present;
  for (const auto& e : expectations()) listed.insert(e.file);
  for (const auto& entry : fs::directory_iterator(kCorpus))
    if (entry.path().extension() == ".yaml") present.insert(entry.path().filename().string());
  EXPECT_EQ(listed, present);
  EXPECT_GE(present.size(), 30u);
}

TEST(BadInputs, EveryFileIsRejectedCleanlyByEveryCommand) {
  for (const auto& e : expectations()) {
    const std::string path = (kCorpus / e.file).string();
    const fs::path out_dir = fs::path(::testing::TempDir()) / ("bad_out_" + e.file);
    fs::remove_all(out_dir);
    for (const std::string& cmd :
         {"check " + path, "simulate " + path + " --out " + out_dir.string(),
          "solve " + path + " --json --out " + out_dir.string()}) {
      const Result r = run(cmd, e.file);
      EXPECT_EQ(r.status, 2) << cmd << "\n" << r.err;
      EXPECT_EQ(r.err.rfind("vsaopt: " + path, 0), 0u) << cmd << ": " << r.err;
      EXPECT_NE(r.err.find(path + e.fragment), std::string::npos)
          << cmd << "\n  expected: " << e.fragment << "\n  got:      " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << cmd;
      EXPECT_TRUE(r.out.empty()) << cmd;
      EXPECT_FALSE(fs::exists(out_dir)) << cmd;
    }
  }
}

// Too large to keep in the repository: made here, just over the cap.
TEST(BadInputs, OversizedFileIsRefusedBeforeParsing) {
  const fs::path big = fs::path(::testing::TempDir()) / "oversized.yaml";
  {
    std::ofstream out(big);
    out << "name: '" << std::string((1 << 20) + 1, 'x') << "'\n";
  }
  const Result r = run("check " + big.string(), "oversized");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("file is larger than 1048576 bytes"), std::string::npos) << r.err;
}

TEST(BadInputs, UnwritableOutputFailsWithoutLeavingFiles) {
  const fs::path blocker = fs::path(::testing::TempDir()) / "not_a_folder";
  { std::ofstream(blocker) << "x"; }
  const Result r =
      run("solve " VSAOPT_SOURCE_DIR "/examples/case_a.yaml --out " + (blocker / "sub").string(),
          "unwritable");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot create the output folder"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
