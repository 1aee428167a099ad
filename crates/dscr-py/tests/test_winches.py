"""Pulleys and spools come through the robot file: the module's results with them equal the
CLI's to the last bit, motor angles included."""

import csv
import io
import pickle
import subprocess

import numpy as np
import pytest

import dscr

WINCHES = '''name = "two pulleys, four spools"

[[cables]]
anchor = [-4.0, -3.0, 0.0]
[cables.pulley]
radius = 0.03
axis = [0.0, 0.0, 1.0]
[cables.spool]
radius = 0.03
reference_length = 5.4
buildup = 1.25e-5
gear_ratio = 5.0

[[cables]]
anchor = [-4.0, 3.0, 0.0]
[cables.pulley]
radius = 0.05
axis = [1.0, 0.0, 0.0]
[cables.spool]
radius = 0.03
reference_length = 5.4

[[cables]]
anchor = [4.0, 3.0, 0.0]
[cables.spool]
radius = 0.03
reference_length = 5.4
gear_ratio = -5.0

[[cables]]
anchor = [4.0, -3.0, 0.0]
[cables.spool]
radius = 0.03
reference_length = 5.4
mechanical_advantage = 2.0

[uncertainty]
anchor_radius = 0.25
'''


@pytest.fixture
def winches():
    return dscr.Robot.from_toml(WINCHES)


def run(cli, robot_file, *args, stdin):
    done = subprocess.run([cli, "--robot", str(robot_file), *args], input=stdin, capture_output=True, text=True, timeout=120)
    assert done.returncode in (0, 1), done.stderr
    return list(csv.DictReader(io.StringIO(done.stdout)))


def values(rows, names):
    return np.array([[float(r[n]) if r[n] else np.nan for n in names] for r in rows])


def test_the_model_has_pulleys_and_spools(winches, poses):
    assert winches.has_pulleys and winches.has_spools
    L = winches.ik(poses)
    # Over a pulley the cable is longer than the straight distance.
    straight = np.linalg.norm(poses[:, None, :] - winches.anchors[None], axis=2)
    assert (L[:, :2] > straight[:, :2]).all()
    np.testing.assert_allclose(L[:, 2:], straight[:, 2:], rtol=0, atol=1e-12)
    M = winches.motor_angles(poses)
    np.testing.assert_allclose(winches.readings_from_motor_angles(M), L, rtol=0, atol=1e-9)
    sol = winches.fk(M, motor_angles=True)
    np.testing.assert_allclose(sol.positions, poses, rtol=0, atol=1e-8)


def test_ik_and_motor_angles_equal_the_cli(cli, winches, poses, tmp_path):
    robot_file = tmp_path / "winches.toml"
    robot_file.write_text(WINCHES)
    text = "x,y,z\n" + "".join(",".join(repr(float(v)) for v in p) + "\n" for p in poses)
    rows = run(cli, robot_file, "ik", stdin=text)
    np.testing.assert_array_equal(winches.ik(poses), values(rows, ["l1", "l2", "l3", "l4"]))
    np.testing.assert_array_equal(winches.motor_angles(poses), values(rows, ["m1", "m2", "m3", "m4"]))


@pytest.mark.parametrize("method", ["least-squares", "nonlinear"])
def test_fk_from_motor_angles_equals_the_cli(cli, winches, poses, tmp_path, method):
    robot_file = tmp_path / "winches.toml"
    robot_file.write_text(WINCHES)
    M = winches.motor_angles(poses[:50]) + np.random.default_rng(4).normal(0, 0.5, (50, 4))
    M[3] = [np.nan, 0, 0, 0]
    text = "m1,m2,m3,m4\n" + "".join(",".join(repr(float(v)) for v in m) + "\n" for m in M)
    rows = run(cli, robot_file, "fk", "--method", method, stdin=text)
    sol = winches.fk(M, method=method, motor_angles=True)
    np.testing.assert_array_equal(sol.positions, values(rows, ["x", "y", "z"]))
    assert sol.errors == [r["error"] or None for r in rows]
    tracked = dscr.Tracker(winches, method=method, motor_angles=True).track(M)
    rows = run(cli, robot_file, "track", "--method", method, stdin=text)
    np.testing.assert_array_equal(tracked.positions, values(rows, ["x", "y", "z"]))
    assert tracked.errors == [r["error"] or None for r in rows]


def test_a_robot_pickles_through_its_file(winches):
    again = pickle.loads(pickle.dumps(winches))
    assert again == winches and again.to_toml() == winches.to_toml()


SAGGING = """name = "ARAS-CAM, 2 kg on 2 mm steel"
[platform]
mass = 2.0
""" + "".join(
    f"[[cables]]\nanchor = [{x}, {y}, 0.0]\nea = 200000.0\nmass_per_length = 0.015\n"
    for x, y in [(-4.0, -3.0), (-4.0, 3.0), (4.0, 3.0), (4.0, -3.0)]
)


def test_ik_of_sagging_cables_equals_the_cli(cli, poses, tmp_path):
    # A robot whose cables sag and stretch: ik gives the sag model's unstrained lengths, as
    # `dscr ik` does, longer or shorter than the chords by millimetres mid-workspace.
    robot = dscr.Robot.from_toml(SAGGING)
    robot_file = tmp_path / "sagging.toml"
    robot_file.write_text(SAGGING)
    text = "x,y,z\n" + "".join(",".join(repr(float(v)) for v in p) + "\n" for p in poses)
    rows = run(cli, robot_file, "ik", stdin=text)
    L = robot.ik(poses)
    np.testing.assert_array_equal(L, values(rows, ["l1", "l2", "l3", "l4"]))
    chords = np.linalg.norm(poses[:, None, :] - robot.anchors[None], axis=2)
    assert np.nanmax(np.abs(L - chords)) > 1e-4
    assert np.nanmedian(np.abs(L - chords)) < 0.01


def test_tensions_equal_the_cli(cli, poses, tmp_path):
    # The statics of a 2 kg platform on straight cables, and the sag model's tensions.
    straight = dscr.Robot.aras_cam().to_toml() + "\n[platform]\nmass = 2.0\n"
    far = np.vstack([poses[:20], [[4.5, 0.0, -2.0]]])  # the last: a cable would push
    for text in (straight, SAGGING):
        robot = dscr.Robot.from_toml(text)
        robot_file = tmp_path / "robot.toml"
        robot_file.write_text(text)
        stdin = "x,y,z\n" + "".join(",".join(repr(float(v)) for v in p) + "\n" for p in far)
        rows = run(cli, robot_file, "ik", "--tensions", stdin=stdin)
        T, feasible = robot.tensions(far)
        np.testing.assert_array_equal(T, values(rows, ["t1", "t2", "t3", "t4"]))
        assert list(feasible) == [r["feasible"] == "true" for r in rows]
        # The tensions hold the weight: straight, along the chords.
        if text is straight:
            u = robot.anchors[None] - far[:, None, :]
            u /= np.linalg.norm(u, axis=2)[..., None]
            net = (T[..., None] * u).sum(axis=1)
            np.testing.assert_allclose(net, np.tile([0.0, 0.0, 2.0 * 9.81], (len(far), 1)), atol=1e-9)
            assert not feasible[-1] and feasible[:-1].all()
        else:
            assert np.isnan(T[-1]).all() and not feasible[-1]
    single, ok = dscr.Robot.from_toml(straight).tensions([0.0, 0.0, -2.0])
    assert single.shape == (4,) and ok is True
    with pytest.raises(ValueError, match="platform"):
        dscr.Robot.aras_cam().tensions([0.0, 0.0, -2.0])


@pytest.mark.parametrize("check", [False, True])
def test_sag_fk_equals_the_cli_and_finds_the_pose(cli, poses, tmp_path, check):
    robot = dscr.Robot.from_toml(SAGGING)
    robot_file = tmp_path / "sagging.toml"
    robot_file.write_text(SAGGING)
    P = poses[:40]
    L = robot.ik(P)
    sol = robot.fk(L, method="sag", check_equilibria=check)
    np.testing.assert_allclose(sol.positions, P, rtol=0, atol=1e-9)
    args = ["fk", "--method", "sag"] + (["--check-equilibria"] if check else [])
    stdin = "l1,l2,l3,l4\n" + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in L)
    rows = run(cli, robot_file, *args, stdin=stdin)
    np.testing.assert_array_equal(sol.positions, values(rows, ["x", "y", "z"]))
    np.testing.assert_array_equal(sol.residual_rms, values(rows, ["residual_rms"])[:, 0])
    # The straight model on the same readings says it ignores the sag.
    straight = robot.fk(L, method="nonlinear")
    assert all("straight-cable-model" in w for w, e in zip(straight.warnings, straight.errors) if e is None)
    assert "other-equilibrium" in dscr.WARNING_CODES and "sag" in dscr.METHODS
