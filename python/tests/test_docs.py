"""docs/python.md's worked example runs as written (from the repository root, as it says) and
says what it prints."""

import contextlib
import io
import os
import re

import pytest

from conftest import SOURCE


@pytest.mark.heavy
def test_the_worked_example_runs(vsaopt):
    text = (SOURCE / "docs" / "python.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    printed = io.StringIO()
    here = os.getcwd()
    os.chdir(SOURCE)
    try:
        with contextlib.redirect_stdout(printed):
            exec(compile(code, "docs/python.md", "exec"), {})
    finally:
        os.chdir(here)
    first = printed.getvalue().splitlines()[0].split()
    assert first[:2] == ["converged", "collocation"]
    assert first[2].startswith("3.0474")  # the README's QA-joint answer, 3.04747 rad/s
