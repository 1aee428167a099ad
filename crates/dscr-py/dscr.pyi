"""Kinematics of suspended cable robots from NumPy (type stubs of the Rust extension).

Every length, position and coordinate is in metres, in the robot's frame (z up); motor
angles are in degrees. Array arguments accept anything NumPy converts to float64 (lists,
float32, int, non-contiguous arrays); a wrong shape raises ValueError naming the argument.
"""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str
METHODS: List[str]
"""The forward-kinematics methods: "conventional", "least-squares", "nonlinear", "geometric", "sag"."""
WARNING_CODES: List[str]
"""The codes a solution's warnings can have ("near-singular", "inconsistent-lengths", ...)."""

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]

class RobotFileError(ValueError):
    """A robot file that cannot be read."""

    line: int
    """Line of the offending text, from 1 (0 when unknown)."""
    column: int
    """Column of the offending text, from 1 (0 when unknown)."""
    key: Optional[str]
    """The key at that line (``cables[0].anchor``), when known."""

class Robot:
    """A suspended cable robot: anchors (m), cables (pulleys, spools, sag model) and settings,
    as a robot file describes them. Immutable and thread-safe."""

    @staticmethod
    def aras_cam() -> "Robot":
        """The built-in ARAS-CAM robot: anchors at the corners of an 8 m x 6 m rectangle at
        z = 0 m, anchor radius 0.25 m."""
    @staticmethod
    def from_toml(text: str) -> "Robot":
        """A robot from a robot file's text (TOML); raises RobotFileError."""
    @staticmethod
    def from_file(path: Union[str, "os.PathLike[str]"]) -> "Robot":
        """A robot from the robot file at ``path``; raises OSError or RobotFileError."""
    @staticmethod
    def from_anchors(anchors: ArrayLike, name: str = "") -> "Robot":
        """A robot with straight cables from an (n, 3) array of anchors (m), n >= 3."""
    @property
    def name(self) -> str:
        """The robot's name ("" when it has none)."""
    @property
    def n_cables(self) -> int:
        """Number of cables n."""
    @property
    def anchors(self) -> FloatArray:
        """The anchors, (n, 3) float64 (m), cable 1 first."""
    @property
    def length_offsets(self) -> FloatArray:
        """Each cable's length offset, (n,) (m)."""
    @property
    def anchor_radius(self) -> Optional[float]:
        """Anchor-uncertainty radius R (m), or None."""
    @property
    def length_tolerance(self) -> Optional[float]:
        """Length tolerance (m), or None."""
    @property
    def workspace(self) -> Tuple[FloatArray, FloatArray]:
        """The workspace box (min, max), two (3,) arrays (m)."""
    @property
    def has_pulleys(self) -> bool:
        """Whether any cable runs over a pulley."""
    @property
    def has_spools(self) -> bool:
        """Whether every cable has a spool (motor angles available)."""
    def to_toml(self) -> str:
        """The robot file's text (TOML)."""
    def __reduce__(self) -> Tuple[Any, Tuple[str]]:
        """Pickling goes through the robot file's text."""
    @overload
    def ik(self, P: ArrayLike) -> FloatArray: ...
    @overload
    def ik(self, P: ArrayLike, *, return_errors: bool) -> Any: ...
    def ik(self, P: ArrayLike, *, return_errors: bool = False) -> Any:
        """Cable-length readings (m) at positions P (m): (3,) -> (n,), (N, 3) -> (N, n).
        Failing rows are NaN; ``return_errors=True`` returns (L, errors)."""
    def motor_angles(self, P: ArrayLike, *, return_errors: bool = False) -> Any:
        """Motor angles (degrees) at positions P (m); shapes as ``ik``."""
    def tensions(self, P: ArrayLike, *, return_errors: bool = False) -> Any:
        """Cable tensions (N) holding the platform at positions P (m), as ``dscr ik --tensions``:
        ``(T, feasible)``, T (n,) or (N, n), feasible a bool or an (N,) bool array; with
        ``return_errors=True`` ``(T, feasible, errors)``. Needs ``[platform] mass``."""
    def readings_from_motor_angles(self, M: ArrayLike, *, return_errors: bool = False) -> Any:
        """Length readings (m) from motor angles M (degrees), (n,) or (N, n)."""
    def fk(
        self,
        L: ArrayLike,
        method: str = "nonlinear",
        *,
        anchor_radius: Optional[float] = None,
        length_tolerance: Optional[float] = None,
        condition_limit: float = 100.0,
        tolerance: Optional[float] = None,
        home_correction: bool = True,
        max_iterations: Optional[int] = None,
        check_equilibria: bool = False,
        motor_angles: bool = False,
    ) -> "FkSolution":
        """Forward kinematics: positions (m) from readings L (m), (n,) or (N, n), in parallel.
        anchor_radius, length_tolerance, tolerance in m; condition_limit has no unit."""
    def sensitivity(
        self,
        P: ArrayLike,
        params: Union[None, str, Sequence[str]] = None,
        norm: str = "inf",
        *,
        anchor_bound: Optional[float] = None,
        length_bound: Optional[float] = None,
        pulley_radius_bound: Optional[float] = None,
        return_errors: bool = False,
    ) -> Any:
        """The sensitivity index sigma (m per unit parameter error) at P (m): (3,) -> float,
        (N, 3) -> (N,); a list of sets gives a dict by set name. With anchor_bound and
        length_bound (m): the worst-case position error (m). Failing rows are NaN;
        return_errors=True returns (sigma, errors)."""
    def sensitivity_map(
        self,
        params: str = "all",
        norm: str = "inf",
        *,
        heights: Optional[Sequence[float]] = None,
        step: Optional[float] = None,
    ) -> Dict[str, FloatArray]:
        """A workspace map: xs, ys, heights (m) and sigma of shape (len(heights), len(ys), len(xs))."""

class FkSolution:
    """The result of ``Robot.fk`` for N rows; failing rows have NaN positions and a message."""

    @property
    def method(self) -> str: ...
    @property
    def positions(self) -> FloatArray:
        """(N, 3) positions (m)."""
    @property
    def residual_rms(self) -> FloatArray:
        """(N,) RMS length residual (m)."""
    @property
    def residual_max(self) -> FloatArray:
        """(N,) largest absolute length residual (m)."""
    @property
    def condition(self) -> FloatArray:
        """(N,) condition number of the cable directions (no unit)."""
    @property
    def iterations(self) -> npt.NDArray[np.uint32]:
        """(N,) iterations of an iterative method (0 for a closed form)."""
    @property
    def converged(self) -> npt.NDArray[np.bool_]:
        """(N,) whether the method met its tolerance."""
    @property
    def ok(self) -> npt.NDArray[np.bool_]:
        """(N,) whether each row was solved (errors[i] is None)."""
    @property
    def warnings(self) -> List[List[str]]:
        """N lists of warning codes."""
    @property
    def errors(self) -> List[Optional[str]]:
        """N messages, None for the rows solved."""
    def has_warning(self, code: str) -> npt.NDArray[np.bool_]:
        """(N,) whether each row carries the warning ``code``."""
    @property
    def volume(self) -> Optional[FloatArray]:
        """geometric only: (N,) feasible-region volume (m^3)."""
    @property
    def box_min(self) -> Optional[FloatArray]:
        """geometric only: (N, 3) lower corner of the guaranteed box (m)."""
    @property
    def box_max(self) -> Optional[FloatArray]:
        """geometric only: (N, 3) upper corner of the guaranteed box (m)."""
    @property
    def max_error(self) -> Optional[FloatArray]:
        """geometric only: (N,) guaranteed worst-case error of the estimate (m)."""
    @property
    def model_error(self) -> Optional[FloatArray]:
        """geometric only: (N,) straight-shell model error bound (m)."""
    def __len__(self) -> int: ...

class Tracker:
    """Forward kinematics on a stream, each sample warm-started (as ``dscr track``)."""

    def __init__(
        self,
        robot: Robot,
        method: str = "nonlinear",
        *,
        anchor_radius: Optional[float] = None,
        length_tolerance: Optional[float] = None,
        condition_limit: float = 100.0,
        tolerance: Optional[float] = None,
        home_correction: bool = True,
        max_iterations: Optional[int] = None,
        check_equilibria: bool = False,
        motor_angles: bool = False,
    ) -> None: ...
    def update(self, lengths_row: ArrayLike) -> Dict[str, Any]:
        """The next sample's (n,) readings (m; motor angles in degrees with
        motor_angles=True) -> dict with position (3,) (m), residual_rms,
        residual_max (m), condition, iterations, converged, warnings, error."""
    def track(self, L: ArrayLike) -> FkSolution:
        """Every row of L (N, n) (m) in order, as a stream."""
    def reset(self) -> None:
        """Forget the previous samples."""
    @property
    def method(self) -> str: ...

class Calibration:
    """The result of ``calibrate``."""

    @property
    def robot(self) -> Robot:
        """The calibrated robot."""
    @property
    def anchors(self) -> FloatArray:
        """(n, 3) estimated anchors (m)."""
    @property
    def anchor_std(self) -> FloatArray:
        """(n, 3) standard deviations of the anchors (m)."""
    @property
    def length_offsets(self) -> FloatArray:
        """(n,) estimated length offsets (m)."""
    @property
    def offset_std(self) -> FloatArray:
        """(n,) standard deviations of the offsets (m)."""
    @property
    def poses(self) -> FloatArray:
        """(K, 3) estimated poses (m)."""
    @property
    def residual_rms(self) -> float:
        """RMS length residual (m)."""
    @property
    def pose_residuals(self) -> FloatArray:
        """(K,) RMS residual of each pose (m)."""
    @property
    def outliers(self) -> npt.NDArray[np.int64]:
        """Indices (from 0) of the outlier poses."""
    @property
    def converged(self) -> bool: ...
    def to_dict(self) -> Dict[str, Any]:
        """The report as ``dscr calibrate --json`` writes it."""

def simulate(
    robot: Robot,
    anchor_error: Union[None, str, float] = None,
    *,
    path: Optional[ArrayLike] = None,
    grid: Optional[float] = None,
    points: int = 200,
    length_noise: float = 0.0,
    length_offset: Optional[ArrayLike] = None,
    home: Optional[ArrayLike] = None,
    pulley_radius: Optional[float] = None,
    seed: int = 1,
    trials: Optional[int] = None,
) -> Dict[str, Any]:
    """The paper's simulation: the same dict as ``dscr simulate --json``. anchor_error "5%",
    0.05 or "0.2m"; path (N, 3) (m) or grid step (m); length_noise, length_offset,
    pulley_radius (m); home (3,) (m)."""

def calibrate(
    robot: Robot,
    lengths: ArrayLike,
    known_positions: Optional[ArrayLike] = None,
    *,
    estimate_offsets: bool = False,
    estimate: Sequence[str] = (),
    length_noise: float = 0.5e-3,
    huber: Optional[float] = None,
    motor_angles: bool = False,
) -> Calibration:
    """Anchors (and offsets, radii) from (K, n) readings (m); known_positions (K, 3) (m) with
    NaN rows for unknown poses. length_noise (m); huber in standard deviations."""

def plan_calibration(
    robot: Robot,
    poses: int = 30,
    marks: int = 3,
    *,
    estimate_offsets: bool = False,
    estimate: Sequence[str] = (),
) -> Dict[str, Any]:
    """The poses to drive to: positions (K, 3) (m), marks (K,) bool, predicted_fk_ratio."""
