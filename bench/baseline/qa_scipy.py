"""The QA-joint throw as a researcher without vsaopt would code it: SciPy's solve_ivp and
scipy.optimize.minimize(method="Nelder-Mead") with the paper's penalty (42)-(43).

Same model equations as vsaopt (Table 2 / eq. 36-38: PT2 motor with joint-torque feedback,
exponential spring, motor torque clip), the same reconstructed QA parameters
(vsaopt::model::qa_joint_preset), the same optimizer start (half a period of the linearized
joint before t_f) and initial simplex step (5 % of t_f).
"""

import math
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize

# vsaopt's qa_joint preset (docs/theory.md §2: a, c from the paper; the rest reconstructed).
M, B, KP, KD, TAU_MAX = 1.2, 0.3, 1.0e5, 350.0, 80.0
A, C = 40.0, 15.0
RTOL, ATOL = 1e-9, 1e-12


def spring_torque(phi, sigma):
    """Eq. (36): tau_J = a (exp(c(phi - sigma)) - exp(c(-phi - sigma)))."""
    return A * (math.exp(C * (phi - sigma)) - math.exp(C * (-phi - sigma)))


def rhs(u, sigma):
    """States [theta_d, theta, theta_dot, q, q_dot] (Table 2 order), command u = theta_dot_d."""

    def f(_t, x):
        theta_d, theta, theta_dot, q, q_dot = x
        tau_j = spring_torque(theta - q, sigma)
        tau_m = min(max(KD * (u - theta_dot) + KP * (theta_d - theta), -TAU_MAX), TAU_MAX)
        return [u, theta_dot, (tau_m - tau_j) / B, q_dot, tau_j / M]

    return f


def throw(switch, t_f, v, sigma, samples=400):
    """u = -v until `switch`, then +v until t_f (one back-swing); returns (q_dot(t_f), max|phi|)."""
    switch = min(max(switch, 0.0), t_f)
    x = np.zeros(5)
    peak = 0.0
    for t0, t1, u in ((0.0, switch, -v), (switch, t_f, v)):
        if t1 <= t0:
            continue
        grid = np.linspace(t0, t1, max(2, int(samples * (t1 - t0) / t_f)))
        sol = solve_ivp(rhs(u, sigma), (t0, t1), x, method="LSODA", rtol=RTOL, atol=ATOL,
                        t_eval=grid)
        if not sol.success:
            raise RuntimeError(sol.message)
        peak = max(peak, float(np.max(np.abs(sol.y[1] - sol.y[3]))))
        x = sol.y[:, -1]
    return float(x[4]), peak


def natural_frequency(sigma):
    """omega of the spring linearized at phi = 0: d tau_J/d phi = 2 a c exp(-c sigma)."""
    return math.sqrt(2.0 * A * C * math.exp(-C * sigma) / M)


def penalized(v, sigma, t_f_fixed=None):
    """Eq. (42)-(43): J = -q_dot(t_f) + exp(max|phi| - sigma) where the limit phi <= sigma fails."""

    def j(x):
        t_f = t_f_fixed if t_f_fixed is not None else x[1]
        q_dot, peak = throw(x[0], t_f, v, sigma)
        return -q_dot + (math.exp(peak - sigma) if peak > sigma else 0.0)

    return j


def solve_throw(v, sigma, t_f):
    """One back-swing at fixed t_f by Nelder-Mead; returns (q_dot, switch time, seconds, evals)."""
    start = time.perf_counter()
    x0 = np.array([t_f - math.pi / natural_frequency(sigma)])
    simplex = np.array([x0, x0 + 0.05 * t_f])
    res = minimize(penalized(v, sigma, t_f), x0, method="Nelder-Mead",
                   options={"initial_simplex": simplex, "xatol": 1e-10, "fatol": 1e-12,
                            "maxfev": 3000})
    q_dot, _ = throw(res.x[0], t_f, v, sigma)
    return q_dot, float(res.x[0]), time.perf_counter() - start, int(res.nfev)


def solve_throw_free_final_time(v, sigma, t_range=(0.15, 0.8)):
    """One back-swing with t_f free in t_range (Fig. 7/8): Nelder-Mead over (switch, t_f) from
    t_f mid-range, clamped into the range."""
    start = time.perf_counter()
    t_mid = 0.5 * (t_range[0] + t_range[1])
    x0 = np.array([t_mid - math.pi / natural_frequency(sigma), t_mid])
    base = penalized(v, sigma)

    def j(x):
        return base([x[0], min(max(x[1], t_range[0]), t_range[1])])

    simplex = np.array([x0, x0 + [0.05 * t_mid, 0.0], x0 + [0.0, 0.05 * t_mid]])
    res = minimize(j, x0, method="Nelder-Mead",
                   options={"initial_simplex": simplex, "xatol": 1e-8, "fatol": 1e-10,
                            "maxfev": 3000})
    t_f = min(max(res.x[1], t_range[0]), t_range[1])
    q_dot, peak = throw(res.x[0], t_f, v, sigma)
    return q_dot, peak, time.perf_counter() - start, int(res.nfev)
