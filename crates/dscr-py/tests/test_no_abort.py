"""A sweep of odd arguments through every entry point: each call returns or raises an
ordinary exception (ValueError, TypeError, OverflowError, OSError); none panics (PyO3's
PanicException is a BaseException, which this catches as a failure) or aborts."""

import numpy as np
import pytest

import dscr

ODD = [
    None, 0, -1, 1e308, float("nan"), float("inf"), "text", b"bytes", [], [[]], [1, 2],
    np.zeros(0), np.zeros((0, 3)), np.zeros((0, 4)), np.full((2, 4), np.nan), np.full((2, 3), np.inf),
    np.full((3, 4), -1.0), np.full((3, 4), 1e300), np.zeros((5, 4), dtype=np.float32), np.ones((4, 4), dtype=np.int8),
    np.array([[1 + 2j, 0, 0, 0]]), np.zeros((2, 4, 1)), np.zeros((8, 8))[::2, ::2], np.array(["a", "b", "c"]),
    np.array([None, None, None], dtype=object), {"a": 1}, object(),
]


def calls(robot):
    yield lambda x: robot.ik(x)
    yield lambda x: robot.ik(x, return_errors=True)
    yield lambda x: robot.fk(x)
    yield lambda x: robot.fk(np.full((1, 4), 5.0), method=x)
    yield lambda x: robot.fk(np.full((1, 4), 5.0), anchor_radius=x)
    yield lambda x: robot.fk(np.full((1, 4), 5.0), condition_limit=x)
    yield lambda x: robot.fk(np.full((1, 4), 5.0), method="geometric", tolerance=x)
    yield lambda x: robot.fk(np.full((1, 4), 5.0), max_iterations=x)
    yield lambda x: robot.fk(x, method="geometric")
    yield lambda x: robot.fk(x, method="conventional")
    yield lambda x: robot.motor_angles(x)
    yield lambda x: robot.readings_from_motor_angles(x)
    yield lambda x: robot.sensitivity(x)
    yield lambda x: robot.sensitivity([0, 0, -2], params=x)
    yield lambda x: robot.sensitivity([0, 0, -2], norm=x)
    yield lambda x: robot.sensitivity([[0, 0, -2]], anchor_bound=x, length_bound=0.001)
    yield lambda x: robot.sensitivity_map("lengths", heights=x, step=0.5)
    yield lambda x: robot.sensitivity_map("lengths", heights=[-2.0], step=x)
    yield lambda x: dscr.Robot.from_toml(x)
    yield lambda x: dscr.Robot.from_anchors(x)
    yield lambda x: dscr.Tracker(robot).update(x)
    yield lambda x: dscr.Tracker(robot).track(x)
    yield lambda x: dscr.simulate(robot, anchor_error=x, points=10)
    yield lambda x: dscr.simulate(robot, path=x)
    yield lambda x: dscr.simulate(robot, points=10, length_offset=x)
    yield lambda x: dscr.simulate(robot, points=10, home=x)
    yield lambda x: dscr.simulate(robot, points=10, pulley_radius=x)
    yield lambda x: dscr.calibrate(robot, x)
    yield lambda x: dscr.calibrate(robot, np.full((6, 4), 5.0), x)
    yield lambda x: dscr.calibrate(robot, np.full((6, 4), 5.0), huber=x)
    yield lambda x: dscr.plan_calibration(robot, poses=x)
    yield lambda x: dscr.plan_calibration(robot, poses=5, marks=x)


@pytest.mark.filterwarnings("ignore:anchor_error")
def test_odd_arguments_never_panic(robot):
    for k, call in enumerate(calls(robot)):
        for x in ODD:
            try:
                call(x)
            except (ValueError, TypeError, OverflowError, OSError):
                pass
            except BaseException as e:  # noqa: BLE001 - a panic is what this looks for
                pytest.fail(f"call {k} with {x!r}: {type(e).__name__}: {e}")


def test_a_grid_sweep_of_simulate_stays_in_bounds(robot):
    with pytest.raises(ValueError, match="grid"):
        dscr.simulate(robot, grid=0.001)
