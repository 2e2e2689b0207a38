// `vsaopt design` from the command line (issue 18): bad flags are one-line errors with exit 2 and
// nothing written; a study writes design.json, design.csv, band.csv and plots whose best design
// is the closed form's (test_design.cpp) and whose band `vsaopt sweep` reproduces.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/cli_run.hpp"

namespace vsaopt {
namespace {

namespace fs = std::filesystem;
using testing::run;

fs::path problem_file() {
  const fs::path f = fs::path(::testing::TempDir()) / "vsaopt_design_vs.yaml";
  std::ofstream(f) << "joint:\n  link_inertia: 1.0\n  motor: {model: velocity_source}\n"
                      "  spring: {model: linear, stiffness: 150}\n  deflection_limit: 0.2\n"
                      "control: {motor_velocity: 0.8}\nhorizon: {final_time: [0.1, 0.8]}\n";
  return f;
}

#ifdef VSAOPT_SANITIZER_BUILD
constexpr int kEvaluations = 3;  // ASan runs ~20x slower: the files and the band, not the optimum
#else
constexpr int kEvaluations = 10;
#endif

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("vsaopt_design_" + name);
  fs::remove_all(d);
  return d;
}

TEST(DesignCli, BadFlagsAreOneLineErrorsAndWriteNothing) {
  const fs::path out = fresh("bad");
  const std::string base = "design " + problem_file().string() + " --out " + out.string();
  const std::vector<std::pair<std::string, std::string>> cases{
      {" --vary joint.spring.stiffness=400:100 --over control.motor_velocity=1", "--vary"},
      {" --vary joint.spring.stiffness=100:400 --over control.motor_velocity=1 --metric "
       "avg:objective",
       "--metric"},
      {" --vary joint.spring.stiffness=100:400 --over control.motor_velocity=1 --constraint "
       "'max:torque<=60'",
       "no output 'torque'"},
      {" --vary joint.spring.stiffnes=100:400 --over control.motor_velocity=1", "stiffnes"},
      {" --vary joint.spring.stiffness=100:400 --over control.motor_velocty=1", "motor_velocty"},
      {" --vary joint.spring.stiffness=100:400 --over control.motor_velocity=1 "
       "--max-evaluations 0",
       "--max-evaluations"},
  };
  for (const auto& [flags, expected] : cases) {
    const auto r = run(base + flags);
    EXPECT_EQ(r.status, 2) << flags << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << flags << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << flags;
  }
}

TEST(DesignCli, AStudyWritesItsFilesAndItsBestBandIsASweepOfTheBestDesign) {
  const fs::path out = fresh("vs");
  const auto r = run("design " + problem_file().string() +
                     " --vary joint.spring.stiffness=100:400 --over control.motor_velocity=0.5,1.5"
                     " --metric mean:objective --max-evaluations " +
                     std::to_string(kEvaluations) + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"design.json", "design.csv", "band.csv", "design.png", "design.svg",
                        "band.png", "band.svg"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "design.json");
  const auto j = nlohmann::json::parse(in);
  const double k = j.at("best").at("parameters").at("joint.spring.stiffness").get<double>();
  if (kEvaluations >= 10) {  // enough to reach the bound; test_design.cpp: why, the tolerance
    EXPECT_NEAR(k, 400.0, 2.0);
  }
  const double metric = j.at("best").at("metric").get<double>();
  EXPECT_NEAR(metric, 1.0 + 0.2 * std::sqrt(k), 1e-3 * metric);
  EXPECT_EQ(j.at("start").at("parameters").at("joint.spring.stiffness").get<double>(), 150.0);
  EXPECT_EQ(j.at("evaluations").size(), j.at("evaluations").back().at("number").get<size_t>());
  EXPECT_NE(r.out.find("best           joint.spring.stiffness = "), std::string::npos) << r.out;

  // The best design's band, solved again by `vsaopt sweep`: the same numbers to the CSV's digits.
  char set[64];
  std::snprintf(set, sizeof set, "%.17g", k);
  const fs::path sw = fresh("vs_sweep");
  ASSERT_EQ(run("sweep " + problem_file().string() + " --set joint.spring.stiffness=" + set +
                " --set control.motor_velocity=0.5,1.5 --out " + sw.string())
                .status,
            0);
  std::ifstream csv(sw / "sweep.csv");
  std::string line;
  std::getline(csv, line);
  for (const auto& point : j.at("best").at("band")) {
    ASSERT_TRUE(std::getline(csv, line));
    char objective[32];
    std::snprintf(objective, sizeof objective, ",%.12g,", point.at("output").get<double>());
    EXPECT_NE(line.find(objective), std::string::npos) << line << " vs " << objective;
  }
}

// The example, shortened to three band points and eight designs (the full study takes
// ~9 min here; examples/qa_spring_design.yaml): the best design beats the preset's spring, and
// every design's band was answered.
TEST(DesignCli, TheQaSpringStudyImprovesOnThePreset) {
#ifdef VSAOPT_SANITIZER_BUILD
  GTEST_SKIP() << "24 QA solves: ~10 min under ASan; release build only";
#endif
  const fs::path out = fresh("qa");
  const auto r = run("design " + std::string(VSAOPT_SOURCE_DIR) +
                     "/examples/qa_spring_design.yaml --vary joint.spring.a=20:80 --vary "
                     "joint.spring.c=5:25 --over control.motor_velocity=40deg/s,80deg/s,120deg/s "
                     "--metric mean:speed_gain --max-evaluations 8 --out " +
                     out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(out / "design.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("start").at("parameters").at("joint.spring.a").get<double>(), 40.0);
  EXPECT_GT(j.at("best").at("metric").get<double>(), j.at("start").at("metric").get<double>());
  for (const auto& e : j.at("evaluations")) EXPECT_EQ(e.at("unanswered").get<int>(), 0);
}

}  // namespace
}  // namespace vsaopt
