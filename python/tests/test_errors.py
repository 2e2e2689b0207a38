"""Bad input raises vsaopt.InputError (a ValueError) with the command line's one-line message
and its parts (.file, .line, .key, .message); nothing half-made is returned."""

import pytest

from conftest import EXAMPLES, SOURCE, run_cli

CORPUS = SOURCE / "tests" / "bad_inputs"


def corpus():
    rows = []
    for line in (CORPUS / "expected.tsv").read_text().splitlines():
        if line and not line.startswith("#"):
            name, fragment = line.split("\t", 1)
            rows.append((name, fragment))
    return rows


@pytest.mark.parametrize("name,fragment", corpus())
def test_every_bad_file_raises_the_cli_message(vsaopt, name, fragment):
    path = str(CORPUS / name)
    cli = run_cli("check", path, check=False)
    assert cli.returncode == 2
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.Problem.from_file(path)
    error = caught.value
    assert isinstance(error, ValueError)
    assert cli.stderr == "vsaopt: " + str(error) + "\n"
    assert fragment in str(error)
    assert error.file == path
    assert error.message and str(error).endswith(error.message)
    if error.key is not None:
        assert (": " + error.key + ": ") in str(error)
    if error.line is not None:
        assert str(error).startswith("%s:%d: " % (path, error.line))


def test_a_bad_setting_names_the_key(vsaopt):
    problem = vsaopt.Problem.from_file(str(EXAMPLES / "qa_joint.yaml"))
    with pytest.raises(vsaopt.InputError) as caught:
        problem.with_values({"control.motor_velocity": "fast"})
    assert caught.value.key == "control.motor_velocity"
    assert "[control.motor_velocity=fast]" in str(caught.value)
    with pytest.raises(vsaopt.InputError):
        vsaopt.solve(problem, method="simplex")


def test_text_and_dicts_are_checked_like_files(vsaopt):
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.Problem.from_yaml("joint: {motor: 3}\n")
    assert caught.value.file == "<string>" and caught.value.line == 1
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.Problem.from_dict({"joint": {"link_inertia": -1.0}})
    assert caught.value.file == "<dict>" and caught.value.key == "joint.link_inertia"
    # examples/case_a.yaml as a dict, a unit written as in a file: the same problem, the same
    # answer to the last digit.
    as_dict = {
        "name": "case-a",
        "joint": {"link_inertia": 1.0, "motor": {"model": "velocity_source"},
                  "spring": {"model": "linear", "stiffness": 100}},
        "control": {"motor_velocity": "57.29577951308232 deg/s"},
        "horizon": {"final_time": "1200 ms"},
        "objective": "link_velocity",
    }
    from_file = vsaopt.solve(vsaopt.Problem.from_file(str(EXAMPLES / "case_a.yaml")))
    from_dict = vsaopt.solve(vsaopt.Problem.from_dict(as_dict))
    assert from_dict.objective == pytest.approx(from_file.objective, rel=1e-14)
    assert from_dict.switch_times == pytest.approx(from_file.switch_times, rel=1e-14)
    import numpy as np  # numpy numbers, as a script computes them, are numbers in the dict
    as_dict["joint"]["spring"]["stiffness"] = np.int64(100)
    as_dict["joint"]["link_inertia"] = np.float32(1.0)
    assert vsaopt.solve(vsaopt.Problem.from_dict(as_dict)).objective == from_dict.objective
    with pytest.raises(vsaopt.InputError, match="expected numbers, text"):
        vsaopt.Problem.from_dict({"joint": {"link_inertia": object()}})
    yaml = vsaopt.Problem.from_yaml((EXAMPLES / "case_a.yaml").read_text())
    assert vsaopt.solve(yaml).objective == from_file.objective


def test_commands_are_checked(vsaopt):
    problem = vsaopt.Problem.from_file(str(EXAMPLES / "case_a.yaml"))
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.simulate(problem, [0.5, 0.2])
    assert caught.value.file == "switch_times" and "increase strictly" in str(caught.value)
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.simulate(problem, [0.1], first_level="middle")
    assert caught.value.file == "first_level"
    with pytest.raises(vsaopt.InputError) as caught:
        vsaopt.simulate(problem, [0.1], stiffness=3.0)
    assert caught.value.file == "stiffness"


def test_a_method_that_cannot_take_the_problem_raises_unsupported(vsaopt):
    problem = vsaopt.Problem.from_file(str(EXAMPLES / "case_e.yaml"))
    cli = run_cli("solve", EXAMPLES / "case_e.yaml", "--method", "pmp", check=False)
    assert cli.returncode == 3
    with pytest.raises(vsaopt.UnsupportedProblem) as caught:
        vsaopt.solve(problem, method="pmp")
    assert isinstance(caught.value, ValueError)
    assert str(caught.value) in cli.stderr
