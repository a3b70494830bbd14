"""Physics benchmark: cost of the compiled SRKN6b kernel vs scipy ``solve_ivp`` at equal accuracy.

Case: equal masses, C = 1e8 m, l = 1 km (C_t = 1e5), beta'_0 = 0.6, one orbit from the
equilibrium start (orbit-consistent for e > 0). Accuracy = max |strain - ref| / max |ref| over
the orbit (sampled every degree), ref = the kernel with 4x more steps. The kernel's step count is
searched (grown, then bisected to 1 %) until the accuracy reaches TARGET_ACCURACY; solve_ivp's
rtol likewise
(atol = rtol * 1 km). Everything runs single-threaded (``advance`` is a serial kernel; BLAS and
numba thread pools are pinned to one thread before import).

Run: ``python benchmarks/bench_physics.py [--skip-scipy]``.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from tether_env.physics import (  # noqa: E402
    FormationParams,
    default_steps_per_orbit,
    equilibrium_state,
    simulate,
)
from tether_env.physics.kernel import TETHER_A, TETHER_B  # noqa: E402

TWO_PI = 2.0 * math.pi
LENGTH_M = 1000.0
SPIN_RATE = 0.6
TARGET_ACCURACY = 1e-6
STEP_GROWTH = 1.5
STEP_RESOLUTION = 0.01
FIRST_STEPS_PER_ORBIT = 4000
TIMING_ORBITS = 10
TIMING_REPEATS = 3
# half-decade grid; the first rtol reaching the target is used (coarser grids favour neither side)
RTOLS = tuple(10.0 ** (-k / 2) for k in range(16, 29))
LENGTHS = (LENGTH_M,) * 3


def case(e: float):
    params = FormationParams(eccentricity=e)
    return params, equilibrium_state(params, SPIN_RATE, LENGTHS, orbit_consistent=e > 0)


def kernel_strain(params, state, steps_per_orbit, orbits=1.0):
    traj = simulate(
        params, state, TWO_PI * orbits, output_step_deg=1.0, steps_per_orbit=steps_per_orbit
    )
    return traj.strain


def accuracy(strain, ref) -> float:
    return float(np.max(np.abs(strain - ref)) / np.max(np.abs(ref)))


def search_kernel_steps(params, state) -> tuple[int, float]:
    """Fewest steps/orbit (within STEP_RESOLUTION) with accuracy <= target vs a 4x-finer run:
    geometric growth until it passes, then bisection."""

    def error(steps: int) -> float:
        fine = kernel_strain(params, state, 4 * steps)
        return accuracy(kernel_strain(params, state, steps), fine)

    lo, hi = 0, FIRST_STEPS_PER_ORBIT
    err = error(hi)
    while err > TARGET_ACCURACY:
        lo, hi = hi, int(math.ceil(hi * STEP_GROWTH))
        err = error(hi)
    while lo and hi - lo > STEP_RESOLUTION * hi:
        mid = (lo + hi) // 2
        mid_err = error(mid)
        lo, hi, err = (lo, mid, mid_err) if mid_err <= TARGET_ACCURACY else (mid, hi, err)
    return hi, err


def time_kernel(params, state, steps) -> float:
    """Best-of-N time per orbit [s] over TIMING_ORBITS orbits (coarse output): the process's
    CPU time (single-threaded, so it equals the wall time on an idle machine), which other
    processes sharing the cores do not inflate."""
    end = TWO_PI * TIMING_ORBITS
    simulate(params, state, end, output_step_deg=30.0, steps_per_orbit=steps)  # warm
    best = math.inf
    for _ in range(TIMING_REPEATS):
        t0 = time.process_time()
        simulate(params, state, end, output_step_deg=30.0, steps_per_orbit=steps)
        best = min(best, time.process_time() - t0)
    return best / TIMING_ORBITS


# ---------------------------------------------------------------- plain-numpy reference model
def true_anomaly(t: float, e: float) -> float:
    """Kepler's equation by Newton iteration (numpy only)."""
    if e == 0.0:
        return t
    m = math.fmod(t, TWO_PI)
    ecc = m + e * math.sin(m)
    for _ in range(30):
        step = (ecc - e * math.sin(ecc) - m) / (1.0 - e * math.cos(ecc))
        ecc -= step
        if abs(step) < 1e-15:
            break
    half = 0.5 * ecc
    theta = 2.0 * math.atan2(math.sqrt(1 + e) * math.sin(half), math.sqrt(1 - e) * math.cos(half))
    return theta + (t - m)


def make_rhs(params: FormationParams, lengths: np.ndarray):
    """d/dt of y = (pos (9), vel (9)) in inertial axes: tidal O(1/R^3) + elastic tethers."""
    mu, c, e = params.mu, params.stiffness_m, params.eccentricity

    def rhs(t, y):
        pos = y[:9].reshape(3, 3)
        theta = true_anomaly(t, e)
        n3 = ((1.0 + e * math.cos(theta)) / (1.0 - e * e)) ** 3
        radial_dir = np.array([math.cos(theta), math.sin(theta), 0.0])
        acc = n3 * (3.0 * np.outer(pos @ radial_dir, radial_dir) - pos)
        d = pos[TETHER_B] - pos[TETHER_A]
        dist = np.sqrt(np.sum(d * d, axis=1))
        tension = c * np.maximum(dist / lengths - 1.0, 0.0) / dist
        force = tension[:, None] * d
        np.add.at(acc, TETHER_A, force / mu[TETHER_A, None])
        np.add.at(acc, TETHER_B, -force / mu[TETHER_B, None])
        return np.concatenate([y[9:], acc.ravel()])

    return rhs


def scipy_strain(params, state, method: str, rtol: float):
    lengths = np.asarray(state.unstretched_lengths_m)
    y0 = np.concatenate([state.position_m.ravel(), state.velocity.ravel()])
    t_end = TWO_PI  # one orbit: theta(2 pi) = 2 pi for any e
    from tether_env.physics import time_from_anomaly

    t_eval = np.array(
        [
            time_from_anomaly(th, params.eccentricity)
            for th in np.radians(np.arange(0.0, 361.0, 1.0))
        ]
    )
    t_eval[-1] = t_end
    t0 = time.perf_counter()
    sol = solve_ivp(
        make_rhs(params, lengths),
        (0.0, t_end),
        y0,
        method=method,
        t_eval=t_eval,
        rtol=rtol,
        atol=rtol * LENGTH_M,
    )
    wall = time.perf_counter() - t0
    pos = sol.y[:9].T.reshape(-1, 3, 3)
    d = pos[:, TETHER_B] - pos[:, TETHER_A]
    return np.linalg.norm(d, axis=-1) / lengths - 1.0, wall, sol.nfev


def search_scipy(params, state, method, ref):
    for rtol in RTOLS:
        strain, wall, nfev = scipy_strain(params, state, method, rtol)
        err = accuracy(strain, ref)
        print(
            f"    {method:6s} rtol={rtol:.0e}: accuracy {err:.2e}, {wall:.2f} s, "
            f"{nfev} RHS evaluations",
            flush=True,
        )
        if err <= TARGET_ACCURACY:
            return rtol, err, wall
    return math.nan, err, wall


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-scipy", action="store_true", help="kernel timings only")
    args = parser.parse_args(argv)
    rows = []
    for e in (0.0, 0.1):
        params, state = case(e)
        default = default_steps_per_orbit(params, LENGTHS, SPIN_RATE)
        default_err = accuracy(
            kernel_strain(params, state, default), kernel_strain(params, state, 4 * default)
        )
        steps, err = search_kernel_steps(params, state)
        per_orbit = time_kernel(params, state, steps)
        print(
            f"e = {e}: kernel needs {steps} steps/orbit for accuracy {err:.2e} "
            f"(default {default} steps/orbit gives {default_err:.2e})",
            flush=True,
        )
        row = {
            "e": e,
            "steps": steps,
            "err": err,
            "ms": 1e3 * per_orbit,
            "steps_per_s": steps / per_orbit,
            "default": default,
            "default_ms": 1e3 * time_kernel(params, state, default),
        }
        if not args.skip_scipy:
            ref = kernel_strain(params, state, 4 * steps)
            for method in ("DOP853", "LSODA"):
                rtol, s_err, wall = search_scipy(params, state, method, ref)
                row[method] = (rtol, s_err, wall)
        rows.append(row)
    print_table(rows)


def print_table(rows) -> None:
    print(
        "\nSingle-threaded, C_t = 1e5, beta'_0 = 0.6, equal masses, accuracy target "
        f"{TARGET_ACCURACY:g} (relative strain, 1 orbit)"
    )
    header = (
        f"{'e':>5} | {'steps/orbit':>11} | {'ms/orbit':>8} | {'Msteps/s':>8} | "
        f"{'default spo':>11} | {'ms/orbit@def':>12} | {'DOP853 s/orbit (rtol)':>22} | "
        f"{'x':>6} | {'LSODA s/orbit (rtol)':>21} | {'x':>6}"
    )
    print(header)
    print("-" * len(header))
    for r in rows:
        cells = [
            f"{r['e']:>5g}",
            f"{r['steps']:>11d}",
            f"{r['ms']:>8.2f}",
            f"{r['steps_per_s'] / 1e6:>8.2f}",
            f"{r['default']:>11d}",
            f"{r['default_ms']:>12.2f}",
        ]
        for method in ("DOP853", "LSODA"):
            if method in r:
                rtol, _, wall = r[method]
                # not reached down to the smallest rtol: the ratio is a lower bound
                mark = ">" if math.isnan(rtol) else ""
                tol_text = "not reached" if math.isnan(rtol) else f"{rtol:.0e}"
                cells += [f"{wall:>9.2f} ({tol_text:>11})", f"{mark}{wall / (r['ms'] / 1e3):>5.0f}"]
            else:
                cells += [f"{'-':>22}", f"{'-':>6}"]
        print(" | ".join(cells))


if __name__ == "__main__":
    main()
