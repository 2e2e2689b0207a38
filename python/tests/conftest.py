"""What the binding tests share: the source tree, the command-line tool to compare with, and a
way to run it (ctest sets VSAOPT_SOURCE and VSAOPT_CLI; python/CMakeLists.txt)."""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("VSAOPT_SOURCE", pathlib.Path(__file__).parents[2]))
CLI = os.environ.get("VSAOPT_CLI", str(SOURCE / "build" / "release" / "vsaopt"))
EXAMPLES = SOURCE / "examples"


def run_cli(*args, check=True):
    """The CLI's (exit status, stdout, stderr), with no standard input."""
    done = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=600)
    if check and done.returncode != 0:
        raise AssertionError("vsaopt %s: exit %d: %s" % (" ".join(map(str, args)),
                                                         done.returncode, done.stderr))
    return done


def cli_answer(command, problem_file, out_dir, *flags):
    """summary.json (a dict) and trajectory.csv (column names, rows × columns floats) of a CLI
    solve or simulate written with --out."""
    run_cli(command, problem_file, "--out", out_dir, *flags)
    summary = json.loads((pathlib.Path(out_dir) / "summary.json").read_text())
    lines = (pathlib.Path(out_dir) / "trajectory.csv").read_text().splitlines()
    names = lines[0].split(",")
    rows = [[float(v) for v in line.split(",")] for line in lines[1:]]
    return summary, names, rows


@pytest.fixture(scope="session")
def vsaopt():
    import vsaopt as module
    return module
