"""Calibrate the built-in robot from a log of readings, then map the forward-kinematics error
over the workspace before and after, with Matplotlib (docs/python.md walks through it).

    python crates/dscr-py/examples/calibrate_and_plot.py [OUT.png]

The log is simulated here (anchors installed a few centimetres off, 0.3 mm reading noise);
with a real robot, read yours with numpy.genfromtxt in the same way.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import dscr

# 1. The nominal robot, and the installed one the log comes from (unknown in practice).
nominal = dscr.Robot.aras_cam()
rng = np.random.default_rng(1)
installed = dscr.Robot.from_anchors(nominal.anchors + rng.normal(0.0, 0.05, (4, 3)), "installed")

# 2. A log: drive to the planned poses, record the encoders, measure the 3 reference marks.
plan = dscr.plan_calibration(nominal, poses=30, marks=3)
P = plan["positions"]
L = installed.ik(P) + rng.normal(0.0, 3e-4, (30, 4))
known = np.where(plan["marks"][:, None], P, np.nan)
log = np.column_stack([L, known])
np.savetxt("log.csv", log, delimiter=",", header="l1,l2,l3,l4,x,y,z", comments="")

# 3. Calibrate from the log as read back: readings l1..l4, x, y, z where measured (NaN elsewhere).
table = np.genfromtxt("log.csv", delimiter=",", skip_header=1)
report = dscr.calibrate(nominal, table[:, :4], table[:, 4:], length_noise=3e-4)
print(report)
print("anchor moved (mm):", np.round(1e3 * np.linalg.norm(report.anchors - nominal.anchors, axis=1), 1))
print("anchor std (mm):  ", np.round(1e3 * report.anchor_std.max(axis=1), 2))
print("anchor error (mm):", np.round(1e3 * np.linalg.norm(report.anchors - installed.anchors, axis=1), 2))

# 4. The FK error over the workspace at z = -2 m: nominal anchors, then calibrated ones.
xs = np.linspace(-3.5, 3.5, 141)
ys = np.linspace(-2.5, 2.5, 101)
X, Y = np.meshgrid(xs, ys)
truth = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, -2.0)])
readings = installed.ik(truth)
errors = {}
for label, robot in [("nominal anchors", nominal), ("calibrated anchors", report.robot)]:
    sol = robot.fk(readings, method="nonlinear")
    errors[label] = np.linalg.norm(sol.positions - truth, axis=1).reshape(X.shape)

fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
for ax, (label, e) in zip(axes, errors.items()):
    image = ax.pcolormesh(X, Y, 1e3 * e, shading="auto", cmap="viridis")
    ax.plot(*nominal.anchors[:, :2].T, "r^", label="anchors")
    ax.set_title(f"FK error at z = -2 m, {label}: max {1e3 * e.max():.1f} mm")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    fig.colorbar(image, ax=ax, label="error (mm)")
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "workspace-error.png", dpi=80)
