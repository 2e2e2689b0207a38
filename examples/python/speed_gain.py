#!/usr/bin/env python3
"""Fig. 8 of the paper from Python: the QA-joint's speed gain q_dot(t_f) / theta_dot_max over the
motor velocity, for the stiffness presets sigma = 3 ... 15 deg, as one parallel sweep.

    PYTHONPATH=build/release/python python3 examples/python/speed_gain.py --out out/python

writes speed_gain.png and speed_gain.csv (motor velocity [deg/s], sigma [deg], speed gain, the
final time [s], status). The throws are those of `vsaopt figure 8`: one back-swing, first arc
lower, the release instant t_f free in [0.15, 0.8] s, switching-time optimization.
"""

import argparse
import csv
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vsaopt  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
SIGMAS_DEG = [3, 6, 9, 12, 15]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/python", help="output folder")
    parser.add_argument("--step", type=float, default=5.0,
                        help="motor velocity step [deg/s] over 20 ... 140 deg/s")
    parser.add_argument("--threads", type=int, default=None, help="points solved at once")
    args = parser.parse_args()

    problem = vsaopt.Problem.from_file(str(HERE.parent / "qa_joint.yaml")).with_values({
        "horizon.final_time": [0.15, 0.8],  # t_f free: the best release instant
        "solver.method": "switching_time",
        "solver.switches": 1,
        "solver.first_level": "lower",
        "simulation.samples": 11,
    })
    velocities = np.arange(20.0, 140.0 + 1e-9, args.step)
    rows = vsaopt.sweep(problem, {
        "control.motor_velocity": ["%.10g deg/s" % v for v in velocities],
        "joint.spring.sigma": ["%d deg" % s for s in SIGMAS_DEG],
    }, threads=args.threads, progress=True)

    gain = np.where(rows["speed_gain"] >= 1.0, rows["speed_gain"], np.nan)  # as Fig. 8 draws
    gain = gain.reshape(len(velocities), len(SIGMAS_DEG))
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "speed_gain.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["motor_velocity_deg_s", "sigma_deg", "speed_gain", "final_time_s", "status"])
        for i in range(len(rows["status"])):
            w.writerow([velocities[i // len(SIGMAS_DEG)], SIGMAS_DEG[i % len(SIGMAS_DEG)],
                        "%.12g" % rows["speed_gain"][i], "%.12g" % rows["final_time"][i],
                        rows["status"][i]])

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for k, sigma in enumerate(SIGMAS_DEG):
        ax.plot(velocities, gain[:, k], marker="o", markersize=3, label="σ = %d°" % sigma)
    ax.set_xlabel("motor velocity θ̇_max [°/s]")
    ax.set_ylabel("speed gain q̇(t_f) / θ̇_max [–]")
    ax.set_title("QA-joint: speed gain over motor velocity (Fig. 8)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "speed_gain.png", dpi=120)
    best = np.unravel_index(np.nanargmax(gain), gain.shape)
    print("speed gain: largest %.4g at %.4g deg/s, sigma = %d deg; wrote %s" % (
        gain[best], velocities[best[0]], SIGMAS_DEG[best[1]], os.path.join(args.out,
                                                                            "speed_gain.png")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
