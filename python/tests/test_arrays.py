"""What numpy users rely on: dtypes and shapes, columns that share one block of memory and stay
valid after the Solution is gone, sweeps whose rows are separate solves of their points."""

import gc

import numpy as np
import pytest

from conftest import EXAMPLES


@pytest.fixture(scope="module")
def qa(vsaopt):
    return vsaopt.Problem.from_file(str(EXAMPLES / "qa_joint.yaml"))


def test_columns_are_float64_views_of_one_block(vsaopt):
    solution = vsaopt.solve(vsaopt.Problem.from_file(str(EXAMPLES / "case_a.yaml")))
    t = solution.trajectory["t"]
    assert t.dtype == np.float64 and t.ndim == 1 and t.size > 100
    assert solution.columns.shape == (t.size, len(solution.trajectory))
    for name, column in solution.trajectory.items():
        assert column.shape == t.shape, name
        assert column.flags["C_CONTIGUOUS"], name  # a column of a Fortran-ordered block
        assert np.shares_memory(column, solution.columns), name  # not a copy
    # The costates of a PMP answer: lambda_<state> for every state.
    assert {"lambda_theta", "lambda_q", "lambda_q_dot"} <= set(solution.trajectory)
    assert np.all(np.diff(t) > 0) and t[0] == 0.0 and t[-1] == pytest.approx(1.2)
    assert solution.trajectory["q_dot"][-1] == pytest.approx(solution.objective, rel=1e-9)


def test_columns_outlive_their_solution(vsaopt):
    solution = vsaopt.solve(vsaopt.Problem.from_file(str(EXAMPLES / "case_a.yaml")))
    phi = solution.trajectory["phi"]
    expected = phi.copy()
    del solution
    gc.collect()
    for _ in range(20):  # memory freed and reused would show here
        vsaopt.solve(vsaopt.Problem.from_file(str(EXAMPLES / "case_b.yaml")))
    np.testing.assert_array_equal(phi, expected)
    owner = phi.base  # the whole block, itself a view of the capsule that frees it
    assert owner.shape[1] > 1 and type(owner.base).__name__ == "PyCapsule"


def test_fields_are_summary_json(vsaopt, qa):
    solution = vsaopt.solve(qa)
    d = solution.to_dict()
    # The fields docs/file-format.md promises, with their types (equality with the CLI's
    # summary.json is test_same_answers.py's).
    assert isinstance(solution.objective, float) and solution.objective > 0.0
    assert solution.status in ("optimal", "converged", "suboptimal")
    assert isinstance(solution.method, str) and isinstance(solution.iterations, int)
    assert all(isinstance(t, float) for t in solution.switch_times)
    assert solution.first_level in ("upper", "lower")
    assert solution.final_time == pytest.approx(0.5)
    assert isinstance(solution.optimality, dict) and "verdict" in solution.optimality
    assert solution.units["objective"] == "rad/s"
    for key in d:
        assert getattr(solution, key) == d[key]
        assert key in dir(solution)
    with pytest.raises(AttributeError, match="summary.json's fields"):
        solution.no_such_field
    d["objective"] = 0.0  # a copy: the solution is unchanged
    assert solution.objective != 0.0


@pytest.mark.heavy
def test_sweep_rows_are_separate_solves(vsaopt, qa):
    grid = {"control.motor_velocity": ["30 deg/s", "65 deg/s"], "horizon.final_time": [0.4, 0.5]}
    rows = vsaopt.sweep(qa.with_values({"solver.method": "switching_time"}), grid, threads=2)
    assert len(rows["status"]) == 4
    assert list(rows["control.motor_velocity"]) == ["30 deg/s", "30 deg/s", "65 deg/s", "65 deg/s"]
    assert list(rows["horizon.final_time"]) == [0.4, 0.5, 0.4, 0.5]
    assert rows["objective"].dtype == np.float64 and rows["switches"].dtype == np.int64
    for i in range(4):
        point = qa.with_values({"solver.method": "switching_time",
                                "control.motor_velocity": rows["control.motor_velocity"][i],
                                "horizon.final_time": rows["horizon.final_time"][i]})
        alone = vsaopt.solve(point)
        assert rows["status"][i] == alone.status
        assert rows["objective"][i] == pytest.approx(alone.objective, rel=1e-12, abs=0)
        np.testing.assert_allclose(rows["switch_times"][i], alone.switch_times, rtol=1e-12)
    np.testing.assert_allclose(rows["objective_deg_s"], np.degrees(rows["objective"]))


@pytest.mark.heavy
def test_sweep_statuses_of_points_that_fail(vsaopt):
    problem = vsaopt.Problem.from_file(str(EXAMPLES / "case_e.yaml"))
    rows = vsaopt.sweep(problem, {"solver.method": ["auto", "pmp"]})
    assert rows["status"][0] in ("converged", "optimal", "suboptimal")
    assert rows["status"][1] == "failed" and "PMP" in rows["message"][1]


def test_sweep_values_are_checked_before_any_solve(vsaopt, qa):
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.sweep(qa, {"control.motor_velocity": ["30 deg/s", "-1 banana"]})
    assert caught.value.key == "control.motor_velocity"


@pytest.mark.heavy
def test_reproduce_writes_every_figure_and_the_report(vsaopt, tmp_path):
    lines = []
    done = vsaopt.reproduce(str(tmp_path / "paper"), progress=lines.append)
    assert (tmp_path / "paper" / "report.md").read_text().startswith("#")
    for name in ("fig08.png", "fig08.svg", "fig08.csv", "report.md"):
        assert name in done["files"] and (tmp_path / "paper" / name).stat().st_size > 0
    assert [c["item"] for c in done["cases"]] == list("ABCDEFGH")
    assert all(c["verdict"] for c in done["cases"])
    assert any(line.startswith("[1/") for line in lines) and done["seconds"] > 0
    # An unwritable folder is found before the work (the CLI's exit 1: not bad input).
    started = []
    (tmp_path / "a_file").write_text("")
    with pytest.raises(RuntimeError, match="cannot create the output folder.*not a folder"):
        vsaopt.reproduce(str(tmp_path / "a_file" / "paper"), progress=started.append)
    assert started == []


def test_a_sweep_over_list_values(vsaopt, qa):
    # A free release instant per point: a list value is one entry of its column.
    fast = qa.with_values({"solver.method": "switching_time", "simulation.samples": 11})
    ranges = [[0.3, 0.5], (0.35, 0.6)]
    rows = vsaopt.sweep(fast, {"horizon.final_time": ranges, "joint.spring.sigma": ["9 deg"]})
    column = rows["horizon.final_time"]
    assert column.shape == (2,) and column.dtype == object
    assert list(column) == ranges
    for i, r in enumerate(ranges):
        alone = vsaopt.solve(fast.with_values({"horizon.final_time": r,
                                               "joint.spring.sigma": "9 deg"}))
        assert rows["objective"][i] == alone.objective
        assert r[0] <= rows["final_time"][i] <= r[1]


def test_arms_are_refused_where_the_cli_refuses_them(vsaopt):
    from conftest import run_cli
    arm = vsaopt.Problem.from_file(str(EXAMPLES / "two_link_throw.yaml"))
    with pytest.raises(vsaopt.UnsupportedProblem, match="single joints"):
        vsaopt.sweep(arm, {"horizon.final_time": [0.4, 0.5]})
    cli = run_cli("solve", EXAMPLES / "two_link_throw.yaml", "--method", "pmp", check=False)
    assert cli.returncode == 3
    with pytest.raises(vsaopt.UnsupportedProblem) as caught:
        vsaopt.solve(arm, method="pmp")
    assert cli.stderr == "vsaopt: " + str(caught.value) + "\n"
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.solve(arm, method="simplex")
    assert caught.value.file == "method"
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.simulate(arm, {"shoulder": [0.1]}, stiffness=3.0)
    assert caught.value.file == "stiffness"


def test_the_version_names_the_commit(vsaopt):
    import re
    assert re.fullmatch(r"\d+\.\d+\.\d+(\+g[0-9a-f]{4,40}(\.dirty)?)?", vsaopt.__version__)
    if vsaopt.commit.split()[0] != "unknown":
        assert vsaopt.__version__.split("+g")[1].split(".")[0] == vsaopt.commit.split()[0]
        assert ("uncommitted" in vsaopt.commit) == vsaopt.__version__.endswith(".dirty")
    version = run_version()
    assert version == "vsaopt %s (%s)" % (vsaopt.__version__.split("+")[0], vsaopt.commit)


def run_version():
    from conftest import run_cli
    return run_cli("--version").stdout.strip()


def test_a_sweep_is_a_dataframe_where_pandas_is_there(vsaopt, monkeypatch):
    # Debian's test machines have no pandas; a stand-in module shows the columns handed over.
    import sys
    import types
    handed = []
    fake = types.ModuleType("pandas")
    fake.DataFrame = lambda columns: handed.append(columns) or "a DataFrame"
    monkeypatch.setitem(sys.modules, "pandas", fake)
    problem = vsaopt.Problem.from_file(str(EXAMPLES / "case_a.yaml"))
    assert vsaopt.sweep(problem, {"control.motor_velocity": [0.5, 1.0]}) == "a DataFrame"
    columns = handed[0]
    assert list(columns)[:3] == ["control.motor_velocity", "status", "method"]
    assert all(len(c) == 2 for c in columns.values())
    monkeypatch.setitem(sys.modules, "pandas", None)  # import fails: the dict of columns
    assert isinstance(vsaopt.sweep(problem, {"control.motor_velocity": [0.5]}), dict)
