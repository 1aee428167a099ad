"""Nothing a caller passes aborts the process: bad shapes, dtypes and values raise
ValueError or TypeError naming the argument, and a failing row in a batch is a NaN row."""

import numpy as np
import pytest

import dscr


def test_bad_robot_file_raises_robot_file_error_with_line_and_key():
    text = 'name = "x"\n[[cables]]\nanchor = [0.0, 0.0]\n'
    with pytest.raises(dscr.RobotFileError) as info:
        dscr.Robot.from_toml(text)
    assert isinstance(info.value, ValueError)
    assert info.value.line == 3
    assert info.value.key.startswith("cables[0].anchor")
    with pytest.raises(dscr.RobotFileError) as info:
        dscr.Robot.from_toml(dscr.Robot.aras_cam().to_toml() + "\nunknown_key = 1\n")
    assert info.value.line > 0
    assert "unknown" in str(info.value)


def test_missing_robot_file_is_an_os_error(tmp_path):
    with pytest.raises(OSError):
        dscr.Robot.from_file(tmp_path / "none.toml")


@pytest.mark.parametrize(
    "P",
    [np.zeros((4,)), np.zeros((2, 2)), np.zeros((2, 3, 1)), np.zeros(()), [[1, 2], [3]]],
)
def test_wrong_shapes_name_the_argument(robot, P):
    with pytest.raises((ValueError, TypeError), match="P"):
        robot.ik(P)


def test_wrong_shape_of_lengths(robot):
    with pytest.raises(ValueError, match=r"L must have shape \(4,\) or \(N, 4\)"):
        robot.fk(np.zeros((3, 3)))


def test_not_numbers_is_a_type_error(robot):
    with pytest.raises(TypeError, match="P"):
        robot.ik([["a", "b", "c"]])
    with pytest.raises(TypeError):
        robot.fk(L=object())


def test_other_dtypes_lists_and_views_are_converted(robot, poses):
    L = robot.ik(poses)
    expected = robot.fk(L).positions
    for variant in [L.astype(np.float32), L.tolist(), np.asfortranarray(L), np.repeat(L, 2, axis=0)[::2]]:
        got = robot.fk(variant).positions
        tolerance = 1e-3 if getattr(variant, "dtype", None) == np.float32 else 0.0
        np.testing.assert_allclose(got, expected, atol=tolerance, rtol=0)
    np.testing.assert_array_equal(robot.ik(np.array([[0, 0, -2]], dtype=np.int32)), robot.ik([[0.0, 0.0, -2.0]]))


def test_empty_batches_are_empty(robot):
    assert robot.ik(np.zeros((0, 3))).shape == (0, 4)
    sol = robot.fk(np.zeros((0, 4)))
    assert sol.positions.shape == (0, 3) and sol.errors == [] and len(sol) == 0


def test_a_failing_row_is_nan_with_its_message(robot):
    L = robot.ik([[0.5, 1.0, -2.0], [0.0, 0.0, -2.0]])
    L = np.vstack([L, [np.nan, 5, 5, 5], [-1, 5, 5, 5], [1, 1, 1, 1], [np.inf, 1, 1, 1]])
    sol = robot.fk(L)
    assert sol.ok.tolist() == [True, True, False, False, False, False]
    assert np.isnan(sol.positions[2:]).all()
    assert sol.errors[0] is None and all(isinstance(e, str) and e for e in sol.errors[2:])
    assert "cable 1" in sol.errors[2]
    positions, errors = robot.ik([[0, 0, -2], [np.nan, 0, 0]], return_errors=True)
    assert np.isnan(positions[1]).all() and errors[0] is None and "not finite" in errors[1]
    with pytest.raises(ValueError, match="not finite"):
        robot.ik([np.nan, 0, 0])


def test_bad_options_name_the_option(robot):
    L = robot.ik([[0, 0, -2]])
    with pytest.raises(ValueError, match="method"):
        robot.fk(L, method="newton")
    with pytest.raises(ValueError, match="condition_limit must be at least 1"):
        robot.fk(L, condition_limit=0.5)
    with pytest.raises(ValueError, match="tolerance"):
        robot.fk(L, method="geometric", tolerance=-1.0)
    with pytest.raises(ValueError, match="anchor_radius"):
        robot.fk(L, anchor_radius=float("nan"))
    with pytest.raises(TypeError, match="anchor_radius"):
        robot.fk(L, anchor_radius="big")
    with pytest.raises(ValueError, match="norm"):
        robot.sensitivity([0, 0, -2], norm="1")
    with pytest.raises(ValueError, match="params"):
        robot.sensitivity([0, 0, -2], params="weights")
    with pytest.raises(ValueError, match="lengths_row"):
        dscr.Tracker(robot).update([1.0, 2.0])
    with pytest.raises(ValueError, match="anchor_error"):
        dscr.simulate(robot, anchor_error="five")
    with pytest.raises(ValueError, match="marks"):
        dscr.plan_calibration(robot, poses=2, marks=3)
    with pytest.raises(ValueError, match="known_positions"):
        dscr.calibrate(robot, np.full((5, 4), 5.0), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="lengths"):
        dscr.calibrate(robot, np.zeros((5, 3)))
    with pytest.raises((ValueError, OverflowError, TypeError)):
        robot.fk(L, max_iterations=-1)


def test_tracker_survives_a_bad_sample(robot):
    tracker = dscr.Tracker(robot)
    out = tracker.update([np.nan, 5, 5, 5])
    assert out["error"] and np.isnan(out["position"]).all()
    out = tracker.update(robot.ik([0, 0, -2]))
    assert out["error"] is None
