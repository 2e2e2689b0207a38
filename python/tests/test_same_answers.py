"""vsaopt.solve and vsaopt.simulate give the command line's answers: summary.json field by field
and trajectory.csv to its printed precision (17 significant digits, which read back to the same
doubles, so the comparison is exact)."""

import pathlib

import numpy as np
import pytest

from conftest import EXAMPLES, cli_answer, run_cli

SINGLE_JOINT_EXAMPLES = sorted(
    p.name for p in EXAMPLES.glob("*.yaml") if not p.name.startswith("two_link"))
ARM_EXAMPLES = sorted(p.name for p in EXAMPLES.glob("two_link*.yaml"))

# The wall time of the run is the one field that differs between two runs of the same solve.
VARYING = {"solve_time_s"}


def assert_same_summary(python, cli):
    python = {k: v for k, v in python.items() if k not in VARYING}
    cli = {k: v for k, v in cli.items() if k not in VARYING}
    assert python.keys() == cli.keys()
    for key in cli:
        assert python[key] == cli[key], key


def assert_same_trajectory(solution, names, rows):
    assert list(solution.trajectory) == names
    expected = np.array(rows, dtype=np.float64).reshape(len(rows), len(names))
    for i, name in enumerate(names):
        np.testing.assert_array_equal(solution.trajectory[name], expected[:, i], err_msg=name)


def test_the_examples_are_found():
    assert len(SINGLE_JOINT_EXAMPLES) >= 14 and len(ARM_EXAMPLES) >= 2


# Examples whose solve takes over a second in a release build (and ~10-50 s under ASan).
HEAVY = {"ball_throw.yaml", "case_e.yaml", "case_f.yaml", "case_h.yaml", "hammer_hit.yaml",
         "qa_joint.yaml", "sea_measured_spring.yaml"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.heavy) if n in HEAVY else n
                                  for n in SINGLE_JOINT_EXAMPLES])
def test_solve_equals_the_cli(vsaopt, tmp_path, name):
    summary, names, rows = cli_answer("solve", EXAMPLES / name, tmp_path)
    solution = vsaopt.solve(vsaopt.Problem.from_file(str(EXAMPLES / name)))
    assert_same_summary(solution.to_dict(), summary)
    assert solution.objective == summary["objective"] and solution.status == summary["status"]
    assert_same_trajectory(solution, names, rows)


@pytest.mark.parametrize("name", ["case_a.yaml", "case_e.yaml", "qa_joint.yaml", "case_f.yaml"])
def test_simulate_equals_the_cli(vsaopt, tmp_path, name):
    problem = vsaopt.Problem.from_file(str(EXAMPLES / name))
    for times, level in (("resonant", None), ([0.1, 0.21, 0.33], "lower"), ([], None)):
        flags = ["--switch-times", times if isinstance(times, str) else
                 ",".join(repr(t) for t in times)]
        if level:
            flags += ["--first-level", level]
        out = tmp_path / ("%s_%s" % (len(times), level))
        summary, names, rows = cli_answer("simulate", EXAMPLES / name, out, *flags)
        solution = vsaopt.simulate(problem, times, first_level=level)
        assert_same_summary(solution.to_dict(), summary)
        assert_same_trajectory(solution, names, rows)


def test_settings_are_the_cli_set(vsaopt, tmp_path):
    summary, names, rows = cli_answer(
        "solve", EXAMPLES / "qa_joint.yaml", tmp_path, "--set", "control.motor_velocity=40deg/s",
        "--set", "horizon.final_time=0.4", "--method", "switching_time")
    problem = vsaopt.Problem.from_file(str(EXAMPLES / "qa_joint.yaml")).with_values(
        {"control.motor_velocity": "40deg/s", "horizon.final_time": 0.4})
    solution = vsaopt.solve(problem, method="switching_time")
    assert_same_summary(solution.to_dict(), summary)
    assert_same_trajectory(solution, names, rows)


@pytest.mark.parametrize("name", ARM_EXAMPLES)
def test_arm_examples_read_as_the_cli_checks_them(vsaopt, name):
    problem = vsaopt.Problem.from_file(str(EXAMPLES / name))
    assert problem.is_arm
    assert problem.report() == run_cli("check", EXAMPLES / name).stdout


# A one-link arm small enough to solve in a second: a velocity-source joint on a planar chain.
SMALL_ARM = """
name: small-arm
robot:
  planar_chain:
    - {name: shoulder, length: 0.3, mass: 0.5, com: 0.15, inertia: 2.0e-3}
  joints:
    shoulder:
      motor: {model: velocity_source}
      spring: {model: linear, stiffness: 8}
control:
  motor_velocity: 2 rad/s
horizon:
  final_time: 0.3
objective:
  tip_speed: {point: [0.3, 0, 0], direction: [0, 1, 0]}
solver: {method: switching_time}
"""


@pytest.mark.heavy
def test_an_arm_solve_equals_the_cli(vsaopt, tmp_path):
    path = tmp_path / "small_arm.yaml"
    path.write_text(SMALL_ARM)
    summary, names, rows = cli_answer("solve", path, tmp_path / "out")
    solution = vsaopt.solve(vsaopt.Problem.from_file(str(path)))
    assert solution.status == "converged"
    assert_same_summary(solution.to_dict(), summary)
    assert_same_trajectory(solution, names, rows)


@pytest.mark.parametrize("name", ARM_EXAMPLES)
def test_an_arm_simulate_equals_the_cli(vsaopt, tmp_path, name):
    summary, names, rows = cli_answer(
        "simulate", EXAMPLES / name, tmp_path, "--switch-times", "shoulder=0.1,0.25;elbow=0.3",
        "--first-level", "elbow=lower")
    problem = vsaopt.Problem.from_file(str(EXAMPLES / name))
    solution = vsaopt.simulate(problem, {"shoulder": [0.1, 0.25], "elbow": [0.3]},
                               first_level={"elbow": "lower"})
    assert_same_summary(solution.to_dict(), summary)
    assert_same_trajectory(solution, names, rows)
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.simulate(problem, {"wrist": [0.1]})
    assert caught.value.file == "switch_times" and "a joint of the arm, got 'wrist=0.1'" in str(caught.value)


@pytest.mark.heavy
@pytest.mark.parametrize("name", ARM_EXAMPLES)
def test_an_arm_example_solve_equals_the_cli(vsaopt, tmp_path, name):
    # The examples' own `auto` solves take minutes and stop at their time budget, where no two
    # runs stop at the same point; switching-time optimization with one switch per joint and no
    # direct shooting ends on its own in a few seconds, and exactly reproducibly.
    summary, names, rows = cli_answer(
        "solve", EXAMPLES / name, tmp_path, "--method", "switching_time",
        "--set", "solver.switches=1", "--set", "solver.shooting_intervals=0")
    problem = vsaopt.Problem.from_file(str(EXAMPLES / name))
    solution = vsaopt.solve(problem, method="switching_time", switches=1, shooting_intervals=0)
    assert solution.status == "converged"
    assert_same_summary(solution.to_dict(), summary)
    assert_same_trajectory(solution, names, rows)
