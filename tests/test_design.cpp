// Design studies (issue 18): the specification's syntax, and the outer loop against a design
// whose optimum is known in closed form — the velocity-source joint with |φ| ≤ φ_max, whose
// best throw is v + ω φ_max (docs/theory.md §9) for every v ≤ ω φ_max, so that over a band of v
// the mean is v̄ + φ_max √(K_J/M): largest at the upper bound of K_J, or where a torque
// constraint K_J φ_max ≤ τ cuts it.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vsaopt/design/design.hpp"
#include "vsaopt/design/design_outputs.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/problem_loader.hpp"

namespace vsaopt::design {
namespace {

TEST(DesignSpec, VariablesTakeUnitsAndBoundsInOrder) {
  const Variable a = parse_variable("joint.spring.a=20:80");
  EXPECT_EQ(a.key, "joint.spring.a");
  EXPECT_EQ(a.low, 20.0);
  EXPECT_EQ(a.high, 80.0);
  const Variable s = parse_variable("joint.spring.sigma=3deg:15 deg");
  EXPECT_DOUBLE_EQ(s.low, 3 * std::numbers::pi / 180);
  EXPECT_DOUBLE_EQ(s.high, 15 * std::numbers::pi / 180);
  EXPECT_EQ(s.dimension, io::Dimension::angle);
  const Variable one_unit = parse_variable("joint.spring.sigma=3:15deg");  // as a sweep's range
  EXPECT_DOUBLE_EQ(one_unit.low, s.low);
  EXPECT_DOUBLE_EQ(one_unit.high, s.high);
  for (const char* bad :
       {"k", "k=1", "k=2:1", "k=1:1", "k=a:b", "=1:2", "k=1deg:2s", "k=1:2furlong"})
    EXPECT_THROW(parse_variable(bad), io::InputError) << bad;
}

TEST(DesignSpec, MetricsAndConstraints) {
  EXPECT_EQ(parse_metric("mean:speed_gain").label(), "mean:speed_gain");
  EXPECT_EQ(parse_metric("min:objective").aggregate, Aggregate::min);
  for (const char* bad : {"speed_gain", "avg:objective", "mean:tau_j", "mean:", ""})
    EXPECT_THROW(parse_metric(bad), io::InputError) << bad;
  const Constraint c = parse_constraint("max:tau_j<=60");
  EXPECT_EQ(c.output, "tau_j");
  EXPECT_TRUE(c.at_most);
  EXPECT_EQ(c.bound, 60.0);
  EXPECT_EQ(c.excess(70.0), 10.0);
  const Constraint d = parse_constraint("min:max_abs_deflection >= 9deg");
  EXPECT_FALSE(d.at_most);
  EXPECT_DOUBLE_EQ(d.bound, 9 * std::numbers::pi / 180);
  EXPECT_EQ(d.excess(1.0), d.bound - 1.0);
  for (const char* bad : {"max:tau_j", "tau_j<=60", "max:tau_j<60", "sum:tau_j<=1", "max:<=1"})
    EXPECT_THROW(parse_constraint(bad), io::InputError) << bad;
  EXPECT_DOUBLE_EQ(aggregate(Aggregate::mean, {1, 2, 6}), 3.0);
  EXPECT_TRUE(std::isnan(aggregate(Aggregate::max, {})));
}

const std::string kVelocitySource =
    "joint:\n  link_inertia: 1.0\n  motor: {model: velocity_source}\n"
    "  spring: {model: linear, stiffness: 150}\n  deflection_limit: 0.2\n"
    "control: {motor_velocity: 0.8}\nhorizon: {final_time: [0.1, 0.8]}\n";

TEST(DesignSpec, OutputsAreTheSummaryScalarsAndTheTrajectoryColumns) {
  const ocp::Problem p = io::parse_problem(kVelocitySource, "vs.yaml");
  check_output(p, "tau_j", "--constraint");
  check_output(p, "max_abs_deflection", "--constraint");
  check_output(p, "q_dot", "--constraint");
  try {
    check_output(p, "tau", "--constraint");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tau_j"), std::string::npos) << e.what();
  }
}

Study velocity_source_study() {
  Study s;
  s.problem_text = kVelocitySource;
  s.source = "vs.yaml";
  s.variables = {parse_variable("joint.spring.stiffness=100:400")};
  s.over = {"control.motor_velocity", {"0.5", "1.5"}};  // both ≤ ω_min φ_max = 10 · 0.2
  s.metric = parse_metric("mean:objective");
  return s;
}

/// The closed form of the study's metric at stiffness K: mean v + φ_max √(K/M).
double closed_form(double k) { return 1.0 + 0.2 * std::sqrt(k); }

// The outer loop is the same code in every build; under ASan (~20x slower) its long studies
// would cost ~10 min, so the sanitizer build runs the short study below and the spec tests, and
// the release build all of them.
#ifdef VSAOPT_SANITIZER_BUILD
#define SKIP_LONG_STUDY() GTEST_SKIP() << "a long study: release build only"
#else
#define SKIP_LONG_STUDY() (void)0
#endif

TEST(Design, AShortStudyRunsEveryPhase) {
  Options o;
  o.max_evaluations = 5;
  o.samples = 1;
  const Result r = optimize(velocity_source_study(), o);
  ASSERT_EQ(r.evaluations.size(), 5u);
  EXPECT_EQ(r.evaluations[0].phase, "start");
  EXPECT_EQ(r.evaluations[1].phase, "sample");
  EXPECT_EQ(r.evaluations[2].phase, "local");
  EXPECT_EQ(r.status, "max_evaluations");
  ASSERT_GE(r.best, 0);
  for (const Evaluation& e : r.evaluations)  // the closed form: see below for the tolerance
    EXPECT_NEAR(e.metric, closed_form(e.x[0]), 1e-3 * closed_form(e.x[0])) << e.x[0];
  EXPECT_GT(r.evaluations[r.best].metric, r.evaluations[0].metric);
}

// Tolerances: the inner solves reach v + ωφ_max to 1.5e-4 relative (collocation's simulated
// command, measured over this band; switching-time optimization closer): 1e-3 leaves room and
// still sees a design 1 % off in K_J (0.5 % in ω). COBYLA stops at 1e-3 of the range in K_J
// (0.3 N m/rad); 2 N m/rad is a few of its final steps.
TEST(Design, FindsTheUpperStiffnessBoundAndEveryMetricIsTheClosedForm) {
  SKIP_LONG_STUDY();
  Options o;
  o.max_evaluations = 16;
  const Result r = optimize(velocity_source_study(), o);
  ASSERT_GE(r.best, 0) << r.message;
  EXPECT_TRUE(r.status == "converged" || r.status == "max_evaluations") << r.status;
  const Evaluation& best = r.evaluations[r.best];
  EXPECT_NEAR(best.x[0], 400.0, 2.0);
  EXPECT_NEAR(best.metric, closed_form(400.0), 1e-3 * closed_form(400.0));
  EXPECT_EQ(r.evaluations.front().phase, "start");
  EXPECT_EQ(r.evaluations.front().x[0], 150.0);  // the file's stiffness
  for (const Evaluation& e : r.evaluations) {
    ASSERT_TRUE(e.feasible) << e.number;
    EXPECT_NEAR(e.metric, closed_form(e.x[0]), 1e-3 * closed_form(e.x[0])) << e.x[0];
  }
}

TEST(Design, ATorqueConstraintCutsTheStiffnessWhereItBinds) {
  SKIP_LONG_STUDY();
  // Peak |τ_J| = K_J φ_max at the optimum (the spring at its limit): ≤ 60 N m means K_J ≤ 300.
  Study s = velocity_source_study();
  s.constraints = {parse_constraint("max:tau_j<=60")};
  Options o;
  o.max_evaluations = 20;
  const Result r = optimize(s, o);
  ASSERT_GE(r.best, 0) << r.message;
  const Evaluation& best = r.evaluations[r.best];
  EXPECT_NEAR(best.x[0], 300.0, 3.0);
  EXPECT_LE(best.constraint_values[0], 60.0);
  EXPECT_NEAR(best.metric, closed_form(300.0), 2e-3 * closed_form(300.0));
  bool some_infeasible = false;
  for (const Evaluation& e : r.evaluations) {
    // 60 N m is reached at K_J = 300 (1e-3: the deflection's tolerance of the inner solves).
    if (e.x[0] < 297.0) {
      EXPECT_TRUE(e.feasible) << e.x[0];
    } else if (e.x[0] > 303.0) {
      EXPECT_FALSE(e.feasible) << e.x[0];
    }
    some_infeasible = some_infeasible || !e.feasible;
  }
  EXPECT_TRUE(some_infeasible) << "the search never tried a stiffer spring";
}

TEST(Design, DesignsTheLoaderRefusesAreInfeasibleNeverBest) {
  SKIP_LONG_STUDY();
  // A deflection limit below zero is no valid problem: those designs have no answered band
  // point, carry the loader's message, and the search goes on (the best limit is the largest).
  Study s = velocity_source_study();
  s.variables = {parse_variable("joint.deflection_limit=-0.1:0.3")};
  s.problem_text = kVelocitySource;
  Options o;
  o.max_evaluations = 12;
  const Result r = optimize(s, o);
  ASSERT_GE(r.best, 0);
  EXPECT_GT(r.evaluations[r.best].x[0], 0.28);
  int refused = 0;
  for (const Evaluation& e : r.evaluations)
    if (e.x[0] <= 0.0) {
      ++refused;
      EXPECT_FALSE(e.feasible);
      EXPECT_EQ(e.unanswered, 2);
      EXPECT_NE(e.message.find("deflection_limit"), std::string::npos) << e.message;
    }
  EXPECT_GE(refused, 1) << "no sample below zero: the test tests nothing";
  EXPECT_NE(design_json(s, o, r).find("\"best\""), std::string::npos);
}

TEST(Design, TheSameStudyTakesTheSameSteps) {
  SKIP_LONG_STUDY();
  Options o;
  o.max_evaluations = 6;
  const Result a = optimize(velocity_source_study(), o);
  const Result b = optimize(velocity_source_study(), o);
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t i = 0; i < a.evaluations.size(); ++i)
    EXPECT_EQ(a.evaluations[i].x, b.evaluations[i].x);
  EXPECT_EQ(design_csv(velocity_source_study(), a).substr(0, 60),
            design_csv(velocity_source_study(), b).substr(0, 60));
}

TEST(Design, AStartOutsideTheBoundsOrNotInTheFileIsTheMiddle) {
  Study s = velocity_source_study();
  s.variables = {parse_variable("joint.spring.stiffness=200:400"),
                 parse_variable("joint.link_inertia=0.5:2"), parse_variable("joint.damping=0:1")};
  std::vector<std::string> notes;
  const std::vector<double> x = start_design(s, notes);
  EXPECT_EQ(x, (std::vector<double>{300.0, 1.0, 0.5}));
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("outside"), std::string::npos);
  EXPECT_NE(notes[1].find("not a number in the file"), std::string::npos);
}

}  // namespace
}  // namespace vsaopt::design
