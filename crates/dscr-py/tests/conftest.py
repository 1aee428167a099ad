"""Shared fixtures: the built-in robot, reproducible poses, and the `dscr` binary."""

import os
import pathlib
import shutil

import numpy as np
import pytest

import dscr

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture
def robot():
    return dscr.Robot.aras_cam()


@pytest.fixture
def poses():
    """200 positions (m) inside ARAS-CAM's workspace, away from the anchor plane."""
    rng = np.random.default_rng(2026)
    return np.column_stack(
        [rng.uniform(-3.0, 3.0, 200), rng.uniform(-2.2, 2.2, 200), rng.uniform(-3.5, -0.8, 200)]
    )


def dscr_binary():
    """The `dscr` binary: $DSCR_BIN, else release/dscr or debug/dscr (the one `cargo test`
    builds) under $CARGO_TARGET_DIR or the repository's target/, else `dscr` on PATH."""
    if os.environ.get("DSCR_BIN"):
        return os.environ["DSCR_BIN"]
    targets = [os.environ.get("CARGO_TARGET_DIR"), str(REPO / "target")]
    for target in filter(None, targets):
        for profile in ["release", "debug"]:
            candidate = pathlib.Path(target) / profile / "dscr"
            if candidate.is_file():
                return str(candidate)
    return shutil.which("dscr")


@pytest.fixture
def cli():
    binary = dscr_binary()
    if binary is None:
        pytest.skip(
            "the dscr binary is missing: build it with `cargo build --release -p dscr-cli` "
            "(found through $DSCR_BIN, or as release/dscr or debug/dscr under "
            "$CARGO_TARGET_DIR or target/)"
        )
    return binary
