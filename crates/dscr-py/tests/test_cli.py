"""The module's results equal the `dscr` binary's for the same input, to the last bit: the
CLI writes every number with the shortest digits that read back to the same float64."""

import csv
import io
import json
import subprocess

import numpy as np
import pytest

import dscr


def run(cli, *args, stdin=""):
    done = subprocess.run([cli, *args], input=stdin, capture_output=True, text=True, timeout=120)
    assert done.returncode in (0, 1), done.stderr
    return done.stdout


def table(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    return rows


def column(rows, name):
    return np.array([float(r[name]) if r[name] != "" else np.nan for r in rows])


def lengths_csv(L):
    lines = ["l1,l2,l3,l4"] + [",".join(repr(float(v)) for v in row) for row in L]
    return "\n".join(lines) + "\n"


@pytest.fixture
def readings(robot, poses):
    rng = np.random.default_rng(11)
    L = robot.ik(poses[:60]) + rng.normal(0.0, 3e-3, (60, 4))
    # Rows the CLI and the module must both reject, each with its message.
    return np.vstack([L, [np.nan, 5, 5, 5], [-1.0, 5, 5, 5], [0.1, 0.1, 0.1, 0.1]])


@pytest.mark.parametrize("method", ["conventional", "least-squares", "nonlinear", "geometric"])
def test_fk_equals_the_cli_to_the_last_bit(cli, robot, readings, method):
    L = readings[:20] if method == "geometric" else readings
    rows = table(run(cli, "fk", "--method", method, stdin=lengths_csv(L)))
    sol = robot.fk(L, method=method)
    assert len(rows) == len(L)
    cli_positions = np.column_stack([column(rows, a) for a in "xyz"])
    np.testing.assert_array_equal(sol.positions, cli_positions)
    ok = sol.ok
    for name in ["residual_rms", "residual_max", "condition"]:
        np.testing.assert_array_equal(getattr(sol, name)[ok], column(rows, name)[ok])
    np.testing.assert_array_equal(sol.iterations[ok], column(rows, "iterations")[ok])
    assert [r["warning"] for r, k in zip(rows, ok) if k] == [
        ";".join(w) for w, k in zip(sol.warnings, ok) if k
    ]
    assert [r["error"] or None for r in rows] == sol.errors
    if method == "geometric":
        np.testing.assert_array_equal(sol.volume[ok], column(rows, "volume")[ok])
        np.testing.assert_array_equal(sol.max_error[ok], column(rows, "max_error")[ok])
        for k, axis in enumerate("xyz"):
            np.testing.assert_array_equal(sol.box_min[ok, k], column(rows, axis + "min")[ok])
            np.testing.assert_array_equal(sol.box_max[ok, k], column(rows, axis + "max")[ok])


def test_ik_equals_the_cli_to_the_last_bit(cli, robot, poses):
    text = "x,y,z\n" + "".join(",".join(repr(float(v)) for v in p) + "\n" for p in poses)
    rows = table(run(cli, "ik", stdin=text))
    cli_lengths = np.column_stack([column(rows, f"l{i}") for i in range(1, 5)])
    np.testing.assert_array_equal(robot.ik(poses), cli_lengths)


def test_track_equals_the_cli_to_the_last_bit(cli, robot):
    t = np.linspace(0.0, 2.0, 80)
    path = np.column_stack([2 * np.cos(t), 1.5 * np.sin(t), -2 + 0.3 * t])
    L = robot.ik(path) + np.random.default_rng(1).normal(0, 1e-3, (80, 4))
    rows = table(run(cli, "track", stdin=lengths_csv(L)))
    sol = dscr.Tracker(robot).track(L)
    cli_positions = np.column_stack([column(rows, a) for a in "xyz"])
    np.testing.assert_array_equal(sol.positions, cli_positions)


def test_sensitivity_equals_the_cli_to_the_last_bit(cli, robot, poses):
    P = np.vstack([poses[:50], [np.nan, 0, 0], [0, 0, 0]])
    text = "x,y,z\n" + "".join(",".join(repr(float(v)) for v in p) + "\n" for p in P)
    rows = table(run(cli, "sensitivity", "--params", "lengths,all", stdin=text))
    got, errors = robot.sensitivity(P, params=["lengths", "all"], return_errors=True)
    np.testing.assert_array_equal(got["lengths"], column(rows, "sigma_lengths"))
    np.testing.assert_array_equal(got["all"], column(rows, "sigma_all"))
    assert errors == [r["error"] or None for r in rows]
    assert errors[50] is not None


def test_simulate_equals_the_cli_json(cli, robot):
    cli_json = json.loads(run(cli, "simulate", "--points", "60", "--trials", "5", "--seed", "3", "--json"))
    assert dscr.simulate(robot, anchor_error="5%", points=60, trials=5, seed=3) == cli_json


def test_calibrate_equals_the_cli_json(cli, robot, tmp_path):
    plan = dscr.plan_calibration(robot, poses=20, marks=3)
    P = plan["positions"]
    truth = dscr.Robot.from_anchors(robot.anchors + 0.02, "truth")
    L = truth.ik(P) + np.random.default_rng(2).normal(0, 2e-4, (20, 4))
    known = np.where(plan["marks"][:, None], P, np.nan)
    log = tmp_path / "log.csv"
    lines = ["l1,l2,l3,l4,x,y,z"]
    for row, p, mark in zip(L, P, plan["marks"]):
        xyz = [repr(float(v)) for v in p] if mark else ["", "", ""]
        lines.append(",".join([repr(float(v)) for v in row] + xyz))
    log.write_text("\n".join(lines) + "\n")
    cli_json = json.loads(run(cli, "calibrate", "--input", str(log), "--json"))
    got = dscr.calibrate(robot, L, known).to_dict()
    # What only the CLI knows: the log's line numbers.
    cli_json.pop("outlier_lines")
    cli_json["frame_prior"].pop("description", None)
    got["frame_prior"].pop("description", None)
    assert got == cli_json
