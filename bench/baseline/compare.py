#!/usr/bin/python3
"""vsaopt against the SciPy baseline on the same QA-joint tasks, side by side.

  /usr/bin/python3 bench/baseline/compare.py [--vsaopt build/release/vsaopt] [--grid-points N]

(Debian's interpreter: python3-scipy installs SciPy for /usr/bin/python3 only.)

Task 1: one constrained QA throw (65 deg/s, sigma = 9 deg, phi <= sigma, t_f = 0.38 s, one
back-swing), vsaopt's switching_time (SLSQP, exact gradients) and nelder_mead (the paper's
method) against SciPy Nelder-Mead. Task 2: the Fig. 7 grid (5 sigma x 25 velocities, t_f free):
vsaopt runs the whole grid (`vsaopt sweep`, the computation of `vsaopt figure 7` at rtol 1e-9); SciPy runs N of its points (default 10, a full
grid takes the baseline over an hour) and its total is extrapolated from their median.
Both must reach the same objective to 1e-4 relative where both answers are feasible optima;
SciPy answers that break the deflection limit or stop lower are reported as such (they are the
baseline's failures, not disagreements); a feasible SciPy answer above vsaopt's fails the run.
The time ratio is printed per task.
Medians of several runs; the machine is printed first.
"""

import argparse
import csv
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import qa_scipy  # noqa: E402

DEG = math.pi / 180.0


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            names = [l.split(":", 1)[1].strip() for l in f if l.startswith("model name")]
        cpu = f"{len(names)} x {names[0]}" if names else cpu
    except OSError:
        pass
    import scipy
    return f"{cpu}; Python {platform.python_version()}, SciPy {scipy.__version__}"


def vsaopt_solve(exe, method, repeats=5):
    text = ("joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
            "horizon: {final_time: 0.38}\n"
            f"solver: {{method: {method}, switches: 1}}\n"
            "simulation: {samples: 2, rel_tol: 1.0e-9, abs_tol: 1.0e-12}\n")
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(text)
    try:
        runs = [json.loads(subprocess.run([exe, "solve", f.name, "--json"], check=True,
                                          capture_output=True, text=True).stdout)
                for _ in range(repeats)]
    finally:
        os.unlink(f.name)
    return runs[0]["objective"], statistics.median(r["solve_time_s"] for r in runs)


def agree(a, b, what):
    rel = abs(a - b) / abs(b)
    status = "same objective" if rel <= 1e-4 else "OBJECTIVES DIFFER"
    print(f"    {what}: vsaopt {a:.8f} rad/s, SciPy {b:.8f} rad/s, relative difference "
          f"{rel:.1e} -> {status}")
    return rel <= 1e-4


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vsaopt", default="build/release/vsaopt")
    ap.add_argument("--grid-points", type=int, default=10)
    args = ap.parse_args()
    print("machine:", machine())
    ok = True

    print("\nTask 1: one constrained QA throw (65 deg/s, sigma 9 deg, t_f 0.38 s, one back-swing)")
    runs = [qa_scipy.solve_throw(65 * DEG, 9 * DEG, 0.38) for _ in range(3)]
    base_q, base_t = runs[0][0], statistics.median(r[2] for r in runs)
    print(f"    SciPy Nelder-Mead: {base_t * 1e3:.0f} ms median of 3, {runs[0][3]} evaluations, "
          f"switch at {runs[0][1]:.6f} s")
    for method in ("switching_time", "nelder_mead"):
        q, t = vsaopt_solve(args.vsaopt, method)
        ok &= agree(q, base_q, f"vsaopt {method}")
        print(f"    vsaopt {method}: {t * 1e3:.1f} ms median of 5 -> {base_t / t:.0f}x faster")

    print("\nTask 2: the Fig. 7 grid (5 sigma x 25 velocities, one back-swing, t_f free)")
    grid_yaml = ("joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
                 "horizon: {final_time: [0.15, 0.8]}\n"
                 "solver: {method: switching_time, switches: 1}\n"
                 "simulation: {samples: 11, rel_tol: 1.0e-9, abs_tol: 1.0e-12}\n")
    with tempfile.TemporaryDirectory() as d:
        problem = os.path.join(d, "grid.yaml")
        with open(problem, "w") as f:
            f.write(grid_yaml)
        start = time.perf_counter()
        subprocess.run([args.vsaopt, "sweep", problem, "--set", "joint.spring.sigma=3,6,9,12,15deg",
                        "--set", "control.motor_velocity=20deg/s:140deg/s:5deg/s",
                        "--out", os.path.join(d, "out")], check=False, capture_output=True)
        # Exit status 1 means some points have no feasible throw (outside the velocity window);
        # they are rows with their status, which is what Fig. 7 leaves blank.
        grid_t = time.perf_counter() - start
        with open(os.path.join(d, "out", "sweep.csv")) as f:
            rows = list(csv.DictReader(f))
    # Points where vsaopt found a feasible throw that releases the link faster than the motor
    # (the points Fig. 7 plots).
    points = [(float(r["control.motor_velocity"].replace("deg/s", "")),
               int(r["joint.spring.sigma"].replace("deg", "")), float(r["objective"]) / DEG)
              for r in rows if r["status"] == "converged" and float(r["speed_gain"]) >= 1.0]
    step = max(1, len(points) // args.grid_points)
    sample = points[::step][: args.grid_points]
    times = []
    infeasible = worse = 0
    for v, sigma, vs_q in sample:
        q, peak, t, n = qa_scipy.solve_throw_free_final_time(v * DEG, sigma * DEG)
        times.append(t)
        what = f"v = {v:.0f} deg/s, sigma = {sigma} deg"
        if peak > sigma * DEG * (1 + 1e-6):
            # The penalty (43) is a soft wall: exp(excess) ~ 1 rad/s is less than what a deeper
            # deflection gains, so the baseline may return a throw that breaks phi <= sigma.
            infeasible += 1
            print(f"    {what}: SciPy's throw breaks phi <= sigma by {(peak - sigma * DEG) / DEG:.2f} "
                  f"deg (q_dot {q:.4f} rad/s), vsaopt's keeps it ({vs_q * DEG:.4f} rad/s): "
                  "not comparable")
            continue
        if q < vs_q * DEG * (1 - 1e-4):
            # Nelder-Mead on the penalized objective stopped in a worse local optimum.
            worse += 1
            print(f"    {what}: SciPy stopped at a worse throw, {q:.4f} against vsaopt's "
                  f"{vs_q * DEG:.4f} rad/s (a local optimum of the penalized objective)")
            continue
        ok &= agree(vs_q * DEG, q, what)
    if worse:
        print(f"    {worse} of {len(sample)} SciPy answers stuck in a worse local optimum")
    per_point = statistics.median(times)
    total = per_point * 125
    if infeasible:
        print(f"    {infeasible} of {len(sample)} SciPy answers infeasible (penalty method)")
    print(f"    vsaopt: whole grid {grid_t:.1f} s wall (2 cores, switching_time, {len(rows)} points)")
    print(f"    SciPy: {per_point:.1f} s per point (median of {len(times)}), "
          f"~{total / 60:.0f} min for 125 points on one core -> {total / grid_t:.0f}x")
    print("\nall objectives agree to 1e-4" if ok else "\nSOME OBJECTIVES DIFFER (see above)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
