"""How fast the Python module is against the Rust loop underneath (and scipy).

    python crates/dscr-py/bench.py [--rows 1000000] [--threads N] [--dscr PATH]

Times `robot.ik(P)` and `robot.fk(L)` (nonlinear) for a million poses of the built-in robot
(4 cables), best of 5 calls, and sets them beside `dscr bench --json`'s single-thread Rust
loop (ns per solve, times the rows). `--threads 1` runs the module on one thread (rayon's
RAYON_NUM_THREADS) for the like-for-like ratio. When scipy is installed, solves a few hundred
poses with `scipy.optimize.least_squares` on the same residuals (analytic Jacobian) and gives
the ratio per pose. Prints a Markdown table.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time


def best_of(f, repeat=5):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def rust_loop(dscr_path):
    """ns per solve of `dscr bench` (one thread) for ik and fk nonlinear, or None."""
    if not dscr_path:
        return None
    out = subprocess.run([dscr_path, "bench", "--json", "--seconds", "1"], capture_output=True, text=True, check=True)
    ns = {}
    for line in out.stdout.splitlines():
        m = json.loads(line)
        if (m["task"], m["method"]) in [("ik", "ik"), ("fk", "nonlinear")]:
            ns[m["method"]] = m["ns_per_solve"]
    return ns


def scipy_fk(robot, L):
    """Seconds per pose of scipy's least_squares on |P - A_i| - l_i, from the anchors' centroid
    lowered by 1 m, with the analytic Jacobian; and the largest difference from dscr (m)."""
    import numpy as np
    from scipy.optimize import least_squares

    A = robot.anchors
    start = A.mean(axis=0) - [0.0, 0.0, 1.0]

    def residuals(P, l):
        return np.linalg.norm(P - A, axis=1) - l

    def jacobian(P, l):
        d = P - A
        return d / np.linalg.norm(d, axis=1, keepdims=True)

    t = time.perf_counter()
    positions = np.array([least_squares(residuals, start, jac=jacobian, args=(l,), xtol=1e-12, ftol=1e-12, gtol=1e-12).x for l in L])
    per_pose = (time.perf_counter() - t) / len(L)
    return per_pose, positions


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--threads", type=int, default=None, help="rayon threads (default: all cores)")
    parser.add_argument("--dscr", default=None, help="the dscr binary (default: $DSCR_BIN, target/release/dscr, PATH)")
    parser.add_argument("--scipy-poses", type=int, default=300)
    args = parser.parse_args()
    if args.threads:
        # Read by rayon when its pool starts, at the first batch call.
        os.environ["RAYON_NUM_THREADS"] = str(args.threads)
    import numpy as np

    import dscr

    here = os.path.dirname(os.path.abspath(__file__))
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(here, "..", "..", "target"))
    dscr_path = args.dscr or os.environ.get("DSCR_BIN")
    if not dscr_path and os.path.isfile(os.path.join(target, "release", "dscr")):
        dscr_path = os.path.join(target, "release", "dscr")
    dscr_path = dscr_path or shutil.which("dscr")

    robot = dscr.Robot.aras_cam()
    rng = np.random.default_rng(2026)
    n = args.rows
    P = np.column_stack([rng.uniform(-3.0, 3.0, n), rng.uniform(-2.2, 2.2, n), rng.uniform(-3.5, -0.8, n)])
    L = robot.ik(P)
    t_ik = best_of(lambda: robot.ik(P))
    t_fk = best_of(lambda: robot.fk(L, method="nonlinear"))
    sol = robot.fk(L)
    error = float(np.abs(sol.positions - P).max())
    threads = args.threads or os.cpu_count()
    rust = rust_loop(dscr_path)

    print(f"{n:,} poses of {robot.name} ({robot.n_cables} cables), {threads} thread(s), Python {sys.version.split()[0]}, NumPy {np.__version__}")
    print()
    print("| call | Python (s) | Rust loop, 1 thread (s) | ratio |")
    print("| --- | ---: | ---: | ---: |")
    for name, t, key in [("robot.ik(P)", t_ik, "ik"), ("robot.fk(L), nonlinear", t_fk, "nonlinear")]:
        if rust:
            r = rust[key] * n * 1e-9
            print(f"| `{name}` | {t:.3f} | {r:.3f} | {t / r:.2f} |")
        else:
            print(f"| `{name}` | {t:.3f} | (no dscr binary) | |")
    print()
    print(f"largest |fk(ik(P)) - P|: {error:.1e} m")
    try:
        import scipy
    except ImportError:
        print("scipy is not installed: no least_squares comparison (pip install scipy)")
        return
    k = args.scipy_poses
    noisy = L[:k] + rng.normal(0.0, 1e-3, (k, robot.n_cables))
    per_pose, positions = scipy_fk(robot, noisy)
    ours = robot.fk(noisy).positions
    t_ours = best_of(lambda: robot.fk(noisy)) / k
    print()
    print(f"scipy {scipy.__version__} least_squares on {k} noisy poses: {per_pose * 1e3:.3f} ms a pose; "
          f"dscr fk: {t_ours * 1e6:.2f} us a pose ({per_pose / t_ours:,.0f} times faster); "
          f"largest difference {np.abs(positions - ours).max():.1e} m")


if __name__ == "__main__":
    main()
