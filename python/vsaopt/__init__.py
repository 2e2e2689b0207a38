"""vsaopt: optimal control of elastic and variable-stiffness robot joints, from Python.

The same library as the ``vsaopt`` command line, with the same validation and the same answers
(docs/python.md)::

    import vsaopt
    problem = vsaopt.Problem.from_file("examples/qa_joint.yaml")
    solution = vsaopt.solve(problem)
    solution.objective, solution.status        # q_dot(t_f) [rad/s], "converged"
    solution.trajectory["phi"]                 # numpy array, the deflection [rad]

Units are SI (rad, rad/s, s, N m) wherever a number has no unit written with it; values given
as text may carry units as in problem files ("9 deg", "65 deg/s", "120ms").
"""

import json
import sys

from . import _vsaopt

InputError = _vsaopt.InputError
InputError.__module__ = __name__
InputError.__doc__ = (
    "A problem file, text, dict or argument that is not valid (a ValueError). Its message is "
    "the command line's one line; .file, .line, .key and .message say where and what was "
    "expected (.line and .key are None where unknown)."
)
UnsupportedProblem = _vsaopt.UnsupportedProblem
UnsupportedProblem.__module__ = __name__
UnsupportedProblem.__doc__ = (
    "A valid problem that the requested method cannot take (the command line's exit status 3); "
    "the message says why. A ValueError."
)

commit = _vsaopt.commit()
"""The git commit the library was built from."""


def _local_version(release, built_from):
    """PEP 440: '0.1.0+g1a2b3c4' (a '.dirty' suffix for uncommitted changes)."""
    words = built_from.split()
    if not words or words[0] == "unknown":
        return release
    label = "g" + words[0]
    if "uncommitted" in built_from:
        label += ".dirty"
    return release + "+" + label


__version__ = _local_version(_vsaopt.version(), commit)

__all__ = [
    "InputError",
    "UnsupportedProblem",
    "Problem",
    "Solution",
    "solve",
    "simulate",
    "sweep",
    "reproduce",
    "__version__",
]


def _as_text(value):
    """A setting's value as the loader reads it: numbers exactly (17 digits), text as written."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if hasattr(value, "item") and not isinstance(value, str):  # numpy scalars
        return _as_text(value.item())
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):  # a range such as a free t_f: [t_min, t_max]
        return "[" + ", ".join(_as_text(v) for v in value) + "]"
    raise _bad_argument("value", "expected a number or text, got " + repr(value))


def _json_value(value):
    """What json cannot write by itself: numpy scalars and arrays, as numbers and lists."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise _bad_argument("dict", "expected numbers, text, lists and dicts, got " + repr(value))


def _bad_argument(name, message):
    """An InputError for a Python argument, with the fields the library's errors carry."""
    error = InputError(name + ": " + message)
    error.file, error.line, error.key, error.message = name, None, None, message
    return error


class Problem:
    """A validated problem: a single joint (``joint:``) or a multi-joint arm (``robot:``) with
    its control, horizon, objective and solver. Make one with :meth:`from_file`, :meth:`from_yaml` or :meth:`from_dict`; problems are
    immutable, :meth:`with_values` returns a changed copy."""

    def __init__(self, loaded):
        self._loaded = loaded

    @classmethod
    def from_file(cls, path):
        """Reads and validates a problem file (YAML, docs/file-format.md)."""
        return cls(_vsaopt.load(str(path)))

    @classmethod
    def from_yaml(cls, text, source="<string>"):
        """Validates a problem given as YAML text; messages name it ``source``."""
        return cls(_vsaopt.parse(text, source))

    @classmethod
    def from_dict(cls, d, source="<dict>"):
        """Validates a problem given as a dict with the file's keys (values as in a file: numbers
        in SI units, or text with units such as "9 deg")."""
        return cls(_vsaopt.parse(json.dumps(d, indent=2, default=_json_value), source))

    def with_values(self, values):
        """A new problem with each key path set, e.g. ``{"joint.spring.sigma": "9 deg",
        "control.motor_velocity": 1.2}``: the sweep's key syntax, checked by the loader again."""
        settings = [(str(k), _as_text(v)) for k, v in dict(values).items()]
        return Problem(self._loaded.with_settings(settings))

    @property
    def name(self):
        return self._loaded.name

    @property
    def is_arm(self):
        """Whether this is a multi-joint arm (a ``robot:`` file) rather than a single joint."""
        return self._loaded.is_arm

    @property
    def source(self):
        """The file (or "<string>", "<dict>") the problem came from."""
        return self._loaded.source

    @property
    def settings(self):
        """The (key, value) pairs set by with_values, in order."""
        return list(self._loaded.settings)

    def report(self):
        """The problem with units, as ``vsaopt check`` prints it."""
        return self._loaded.report()

    def __repr__(self):
        extra = ", ".join(k + "=" + v for k, v in self._loaded.settings)
        return "vsaopt.Problem(%r from %s%s)" % (
            self.name,
            self.source,
            " [" + extra + "]" if extra else "",
        )


class Solution:
    """A solve's or simulation's answer: every field of summary.json as an attribute
    (``objective``, ``status``, ``switch_times``, ``optimality``, ...; docs/file-format.md) and
    ``trajectory``, a dict of numpy arrays by trajectory.csv's column names (``t``, ``u``, each
    state, ``phi``, ``tau_j``, costates ``lambda_<state>`` where the method has them).

    The arrays are views of one block of memory that belongs to them, not to the Solution: they
    stay valid after the Solution is gone, and are not copied."""

    def __init__(self, parts):
        summary, names, columns = parts
        self._summary = json.loads(summary)
        self.trajectory = {name: columns[:, i] for i, name in enumerate(names)}
        self.columns = columns
        """All trajectory columns as one (rows, columns) array, in trajectory's order."""

    def __getattr__(self, name):
        summary = self.__dict__.get("_summary", {})
        if name in summary:
            return summary[name]
        raise AttributeError("vsaopt.Solution has no field %r (summary.json's fields: %s)"
                             % (name, ", ".join(sorted(summary))))

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self._summary))

    def to_dict(self):
        """summary.json's fields as a dict (a copy)."""
        return json.loads(json.dumps(self._summary))

    def __repr__(self):
        return "vsaopt.Solution(%s, %s, objective=%s %s)" % (
            self._summary.get("method"),
            self._summary.get("status"),
            self._summary.get("objective"),
            self._summary.get("units", {}).get("objective", ""),
        )


def solve(problem, method=None, **solver_options):
    """Solves ``problem`` as ``vsaopt solve`` does: ``method`` (``"auto"``, ``"pmp"``,
    ``"switching_time"``, ``"collocation"``, ``"nelder_mead"``) and any key of the file's
    ``solver:`` section (``max_time=10``, ``switches=3``, ...) override the problem's. Raises
    UnsupportedProblem where the method cannot take the problem. Ctrl-C stops the solve and
    raises KeyboardInterrupt; the GIL is released while it runs."""
    settings = {"solver." + key: value for key, value in solver_options.items()}
    if settings:
        problem = problem.with_values(settings)
    return Solution(_vsaopt.solve(problem._loaded, "" if method is None else str(method)))


def simulate(problem, switch_times, first_level=None, stiffness=None, rest_until=None):
    """Simulates a bang-bang motor command as ``vsaopt simulate`` does: ``switch_times`` [s] (a
    list, or "resonant" for eq. (10)), the first arc at ``first_level`` ("upper", the default,
    or "lower"; "resonant" chooses its own), an adjustable spring held at ``stiffness`` (K_J [N
    m/rad] or sigma, e.g. "6 deg"; default its preset), u = 0 until ``rest_until`` [s].

    For an arm, one command per joint: ``switch_times`` a dict ``{"shoulder": [0.1, 0.25],
    "elbow": [0.3]}`` (a joint left out does not switch) and ``first_level`` one level for every
    joint or a dict of them."""
    if problem.is_arm:
        if isinstance(switch_times, dict):
            switch_times = ";".join(
                "%s=%s" % (joint, ",".join(_as_text(float(t)) for t in times))
                for joint, times in switch_times.items())
        elif not isinstance(switch_times, str):
            raise _bad_argument("switch_times", "expected a dict of each joint's switch times "
                                "for an arm, e.g. {\"shoulder\": [0.1, 0.25]}")
        if isinstance(first_level, dict):
            first_level = ";".join("%s=%s" % kv for kv in first_level.items())
        times = switch_times
    elif isinstance(switch_times, str):
        times = switch_times
    else:
        times = ",".join(_as_text(float(t)) for t in switch_times)
    return Solution(
        _vsaopt.simulate(
            problem._loaded,
            times,
            first_level or "",
            "" if stiffness is None else _as_text(stiffness),
            "" if rest_until is None else _as_text(rest_until),
        )
    )


def _progress_lines():
    """A progress(done, total) that writes a line on stderr at every tenth of the points."""
    tenth = [1]

    def report(done, total):
        if done * 10 >= tenth[0] * total or done == total:
            sys.stderr.write("vsaopt.sweep: %d/%d points\n" % (done, total))
            while tenth[0] * total <= done * 10:
                tenth[0] += 1

    return report


def sweep(problem, grid, threads=None, progress=None):
    """Solves every combination of ``grid``'s values (``{"key": [values], ...}``, the sweep's
    key syntax; the first key varies slowest) in parallel, as ``vsaopt sweep`` does, and returns
    the columns of sweep.csv: one entry per point in the grid's order, the swept keys with the
    values as given, then ``status``, ``method``, ``objective``, ``objective_deg_s``,
    ``speed_gain``, ``final_time``, ``switches``, ``switch_times`` (a list per point),
    ``max_abs_deflection``, ``deflection_excess``, ``solve_time_s``, ``iterations``,
    ``message`` — numpy arrays, or a pandas DataFrame when pandas can be imported.

    ``threads`` bounds the points solved at once (default: one per core); ``progress`` is
    called as ``progress(done, total)`` after each point (True: a line on stderr). Ctrl-C stops
    the sweep within ~0.1 s and raises KeyboardInterrupt whose ``partial`` holds the columns of
    the points finished before it."""
    import numpy as np

    axes = []
    originals = []
    for key, values in dict(grid).items():
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            values = [values]
        values = list(values)
        texts = [_as_text(v) for v in values]
        axes.append((str(key), texts))
        originals.append(dict(zip(texts, values)))
    if progress is True:
        progress = _progress_lines()
    try:
        raw = _vsaopt.sweep(problem._loaded, axes, int(threads or 0), progress)
    except KeyboardInterrupt as e:
        if hasattr(e, "partial"):
            e.partial = _columns(e.partial, axes, originals, np)
        raise
    return _columns(raw, axes, originals, np)


def _object_column(values, np):
    """One entry per point, each a list or array of its own (never broadcast into 2-D)."""
    column = np.empty(len(values), dtype=object)
    for i, v in enumerate(values):
        column[i] = v
    return column


def _columns(raw, axes, originals, np):
    """The C++ sweep's lists (sweep.csv's columns, in its order) as numpy columns, the axes'
    values as given; a DataFrame with pandas."""
    given = {key: original for (key, _), original in zip(axes, originals)}
    out = {}
    for name, values in raw.items():
        if name == "cancelled":  # which rows are answers: .partial has only those
            continue
        if name in given:
            values = [given[name][text] for text in values]
        if name == "switch_times":
            out[name] = _object_column([np.asarray(t, dtype=np.float64) for t in values], np)
        elif any(isinstance(v, (str, list, tuple)) for v in values):
            out[name] = _object_column(values, np)
        else:
            out[name] = np.asarray(values)
    try:
        import pandas
    except ImportError:
        return out
    return pandas.DataFrame(out)


def reproduce(out_dir="out/paper", progress=True):
    """Every figure and claim of the paper into ``out_dir`` (PNG, SVG, CSV and report.md), as
    ``vsaopt reproduce`` does; returns {"out_dir", "files", "seconds", "cases"}, one dict per
    case A-H with our number, the paper's and the verdict. ``progress``: a line per step on
    stderr (True), a callable taking each line, or None."""
    if progress is True:
        progress = lambda line: sys.stderr.write("vsaopt.reproduce " + line + " ...\n")
    return _vsaopt.reproduce(str(out_dir), progress)
