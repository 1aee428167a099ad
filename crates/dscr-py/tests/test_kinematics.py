"""Values checked independently of the library: NumPy's IK (norms), round trips, and the
paper's least-squares estimator (THEORY.md eqs. 13-19) written in NumPy."""

import numpy as np
import pytest

import dscr


def numpy_ik(anchors, P):
    """Straight cables: l_i = |P - A_i| (m)."""
    return np.linalg.norm(P[:, None, :] - anchors[None, :, :], axis=2)


def numpy_least_squares(anchors, L):
    """The paper's estimator for coplanar anchors at one height: x, y by least squares on the
    cyclic differences 2 (A_j - A_i) . P = l_i^2 - l_j^2 - |A_i|^2 + |A_j|^2 (eq. 18), z from
    cable 1's sphere, below the anchors (eq. 19)."""
    n = len(anchors)
    j = (np.arange(n) + 1) % n
    U = 2.0 * (anchors[j, :2] - anchors[:, :2])
    sq = np.sum(anchors**2, axis=1)
    theta = L**2 - L[:, j] ** 2 - sq + sq[j]
    xy = np.linalg.lstsq(U, theta.T, rcond=None)[0].T
    h2 = L[:, 0] ** 2 - np.sum((xy - anchors[0, :2]) ** 2, axis=1)
    z = anchors[0, 2] - np.sqrt(h2)
    return np.column_stack([xy, z])


def test_ik_is_the_norm_of_the_cable_vectors(robot, poses):
    L = robot.ik(poses)
    assert L.shape == (200, 4) and L.dtype == np.float64
    np.testing.assert_allclose(L, numpy_ik(robot.anchors, poses), rtol=0, atol=1e-12)


def test_ik_of_one_position_is_one_row(robot):
    L = robot.ik([0, 0, -2])
    assert L.shape == (4,)
    np.testing.assert_allclose(L, np.full(4, np.sqrt(16 + 9 + 4)), atol=1e-15)


@pytest.mark.parametrize("method", ["conventional", "least-squares", "nonlinear", "geometric"])
def test_fk_of_ik_is_the_position(robot, poses, method):
    subset = poses[:40] if method == "geometric" else poses
    sol = robot.fk(robot.ik(subset), method=method)
    assert sol.positions.shape == (len(subset), 3)
    assert all(e is None for e in sol.errors)
    assert sol.ok.all() and sol.converged.all()
    if method == "geometric":
        # The centroid of the region the anchor radius allows, not the truth: the truth lies
        # in the guaranteed box and within max_error of the estimate.
        assert (sol.box_min <= subset).all() and (subset <= sol.box_max).all()
        assert (np.linalg.norm(sol.positions - subset, axis=1) <= sol.max_error).all()
    else:
        np.testing.assert_allclose(sol.positions, subset, rtol=0, atol=1e-9)
    assert sol.residual_rms.shape == sol.condition.shape == sol.iterations.shape == (len(subset),)
    assert len(sol.warnings) == len(subset)


def test_least_squares_equals_the_papers_estimator_in_numpy(robot, poses):
    rng = np.random.default_rng(7)
    # Noisy lengths: the estimator's own answer, not the truth, is compared.
    L = robot.ik(poses) + rng.normal(0.0, 2e-3, (len(poses), 4))
    expected = numpy_least_squares(robot.anchors, L)
    sol = robot.fk(L, method="least-squares", anchor_radius=0.5, length_tolerance=0.01)
    np.testing.assert_allclose(sol.positions, expected, rtol=0, atol=1e-9)


def test_nonlinear_minimises_the_length_residuals(robot, poses):
    rng = np.random.default_rng(3)
    L = robot.ik(poses) + rng.normal(0.0, 1e-3, (len(poses), 4))
    sol = robot.fk(L, method="nonlinear")
    r = numpy_ik(robot.anchors, sol.positions) - L
    np.testing.assert_allclose(np.sqrt(np.mean(r**2, axis=1)), sol.residual_rms, rtol=1e-9, atol=1e-15)
    # The gradient of the sum of squares vanishes at the minimum.
    d = sol.positions[:, None, :] - robot.anchors[None, :, :]
    u = d / np.linalg.norm(d, axis=2, keepdims=True)
    gradient = np.einsum("kij,ki->kj", u, r)
    assert np.abs(gradient).max() < 1e-9


def test_geometric_reports_its_region(robot, poses):
    sol = robot.fk(robot.ik(poses[:10]), method="geometric")
    assert sol.volume.shape == (10,) and (sol.volume > 0).all()
    assert sol.box_min.shape == sol.box_max.shape == (10, 3)
    assert (sol.box_min <= sol.positions).all() and (sol.positions <= sol.box_max).all()
    assert (sol.max_error > 0).all()
    np.testing.assert_array_equal(sol.model_error, 0.0)
    plain = robot.fk(robot.ik(poses[:10]))
    assert plain.volume is None and plain.box_min is None


def test_motor_angles_need_spools(robot):
    with pytest.raises(ValueError, match="spool"):
        robot.fk([[5.0, 5.0, 5.0, 5.0]], motor_angles=True)


def test_tracker_follows_a_path(robot):
    t = np.linspace(0.0, 1.0, 50)
    path = np.column_stack([2 * np.cos(t), 1.5 * np.sin(t), -2 + 0.3 * t])
    tracker = dscr.Tracker(robot, method="nonlinear")
    for p, row in zip(path, robot.ik(path)):
        out = tracker.update(row)
        assert out["error"] is None and out["converged"]
        np.testing.assert_allclose(out["position"], p, atol=1e-9)
    tracker.reset()
    batch = tracker.track(robot.ik(path))
    np.testing.assert_allclose(batch.positions, path, atol=1e-9)


def test_sensitivity_is_an_array_per_set(robot, poses):
    sigma = robot.sensitivity(poses, params="lengths", norm="inf")
    assert sigma.shape == (200,) and (sigma > 0).all()
    both = robot.sensitivity(poses, params=["lengths", "all"])
    np.testing.assert_array_equal(both["lengths"], sigma)
    assert (both["all"] >= both["lengths"]).all()
    assert isinstance(robot.sensitivity([0, 0, -2]), float)
    bound = robot.sensitivity(poses[:5], params="all", anchor_bound=0.01, length_bound=0.001)
    assert bound.shape == (5,)
    m = robot.sensitivity_map("lengths", heights=[-1.0, -2.0], step=0.5)
    assert m["sigma"].shape == (2, len(m["ys"]), len(m["xs"]))


def test_robot_file_round_trip(robot, tmp_path):
    text = robot.to_toml()
    assert dscr.Robot.from_toml(text) == robot
    path = tmp_path / "robot.toml"
    path.write_text(text)
    again = dscr.Robot.from_file(path)
    assert again.name == "ARAS-CAM" and again.n_cables == 4
    np.testing.assert_array_equal(again.anchors, robot.anchors)


def test_calibration_recovers_moved_anchors(robot):
    true_anchors = robot.anchors + np.array([[0.05, -0.03, 0.02], [0, 0.04, -0.01], [-0.02, 0, 0.03], [0.01, 0.02, 0]])
    truth = dscr.Robot.from_anchors(true_anchors, "truth")
    plan = dscr.plan_calibration(robot, poses=30, marks=3)
    P = plan["positions"]
    assert P.shape == (30, 3) and plan["marks"].dtype == bool and plan["marks"].sum() == 3
    L = truth.ik(P) + np.random.default_rng(5).normal(0, 1e-4, (30, 4))
    known = np.where(plan["marks"][:, None], P, np.nan)
    rep = dscr.calibrate(robot, L, known, length_noise=1e-4)
    assert np.abs(rep.anchors - true_anchors).max() < 5e-3
    assert rep.anchor_std.shape == (4, 3)
    assert rep.residual_rms < 1e-3
    np.testing.assert_array_equal(rep.robot.anchors, rep.anchors)
    d = rep.to_dict()
    assert d["anchors"] == rep.anchors.tolist()


def test_simulate_returns_the_summary(robot):
    out = dscr.simulate(robot, anchor_error="5%", points=50, seed=1)
    assert isinstance(out, dict) and out
