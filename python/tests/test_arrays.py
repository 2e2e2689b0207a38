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
    assert phi.base is not None  # kept alive by the block it views


def test_fields_are_summary_json(vsaopt, qa):
    solution = vsaopt.solve(qa)
    d = solution.to_dict()
    for key in ("objective", "status", "method", "switch_times", "optimality", "final_time",
                "max_abs_deflection", "solve_time_s", "iterations"):
        assert getattr(solution, key) == d[key]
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
