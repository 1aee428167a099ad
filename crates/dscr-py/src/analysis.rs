//! `dscr.simulate`, `dscr.calibrate` and `dscr.plan_calibration`: the library's simulation and
//! calibration, with NumPy arrays in and out.

use dscr::calibration::{self, CalibrationOptions, Loss, Measurement};
use dscr::sim::{self, AnchorError, SimConfig, SimSummary};
use nalgebra::Vector3;
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{self, array1, array1_of, array2, value_error};
use crate::robot::PyRobot;

/// Most points a `grid` path may have (as `dscr simulate --grid`).
const MAX_GRID_POINTS: usize = 1_000_000;

/// `serde_json`'s text of `value` as Python objects (`json.loads`): the same document as the
/// CLI's `--json`.
fn json_to_python<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| PyValueError::new_err(format!("cannot serialise the report: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Option `name` refused by the library, said with its keyword.
fn setting(name: &str) -> impl FnOnce(dscr::Error) -> PyErr + '_ {
    move |e| PyValueError::new_err(format!("{name}: {e}"))
}

/// The paper's simulation (Section V), as `dscr simulate --json`: a dict with the same members.
///
/// `anchor_error`: "5%" or 0.05 (a fraction of each anchor's horizontal distance from the
/// anchors' centre) or "0.2m" (metres). The path: `path` (an (N, 3) array of positions, m),
/// or a `grid` over the workspace with that step (m), or else the spiral of `points` points.
/// `length_noise` (m, standard deviation), `length_offset` (m, one value or one per cable),
/// `home` (3,) (m), `pulley_radius` (m), `seed`, `trials` (Monte Carlo trials, None for one
/// run). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (robot, anchor_error = None, *, path = None, grid = None, points = 200,
    length_noise = 0.0, length_offset = None, home = None, pulley_radius = None, seed = 1,
    trials = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    anchor_error: Option<&Bound<'py, PyAny>>,
    path: Option<&Bound<'py, PyAny>>,
    grid: Option<f64>,
    points: usize,
    length_noise: f64,
    length_offset: Option<&Bound<'py, PyAny>>,
    home: Option<&Bound<'py, PyAny>>,
    pulley_radius: Option<f64>,
    seed: u64,
    trials: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = &robot.robot;
    let text = match anchor_error {
        None => "5%".to_owned(),
        Some(e) => match e.extract::<String>() {
            Ok(s) => s,
            Err(_) => e
                .extract::<f64>()
                .map(|v| dscr::Shortest(v).to_string())
                .map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(
                        "anchor_error must be a string (\"5%\", \"0.2m\") or a fraction",
                    )
                })?,
        },
    };
    let error: AnchorError = text.parse().map_err(|_| {
        PyValueError::new_err(format!(
            "anchor_error {text:?}: expected {}",
            AnchorError::SYNTAX
        ))
    })?;
    if let Some(fraction) = AnchorError::suspicious_fraction(&text) {
        let message = format!(
            "anchor_error {} is read as a fraction, {} % of each anchor's horizontal distance \
             from the anchors' centre (write \"{0}%\" for {0} %, or \"{0}m\" for metres)",
            text.trim(),
            dscr::Shortest(fraction * 100.0)
        );
        PyErr::warn(
            py,
            &py.get_type::<PyUserWarning>(),
            &std::ffi::CString::new(message).unwrap_or_default(),
            1,
        )?;
    }
    let mut config = SimConfig::default()
        .with_anchor_error(error)
        .map_err(setting("anchor_error"))?
        .with_length_noise(length_noise)
        .map_err(setting("length_noise"))?
        .with_seed(seed);
    if let Some(offsets) = length_offset {
        let floats = convert::floats(py, offsets, "length_offset")?;
        let n = robot.cable_count();
        let offsets = match floats.values.as_slice() {
            [one] => vec![*one; n],
            many if many.len() == n => many.to_vec(),
            many => {
                return Err(PyValueError::new_err(format!(
                    "length_offset has {} values; give one for every cable or one per cable ({n})",
                    many.len()
                )));
            }
        };
        config = config
            .with_length_offsets(offsets)
            .map_err(setting("length_offset"))?;
    }
    if let Some(r) = pulley_radius {
        config = config
            .with_pulley_radius(r)
            .map_err(setting("pulley_radius"))?;
    }
    if let Some(h) = home {
        let [x, y, z] = convert::point(py, h, "home")?;
        config = config
            .with_home(Vector3::new(x, y, z))
            .map_err(setting("home"))?;
    }
    let workspace = robot.workspace_or_default();
    let path: Vec<Vector3<f64>> = match (path, grid) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err("give path or grid, not both"));
        }
        (Some(p), None) => {
            let floats = convert::floats(py, p, "path")?;
            match floats.shape.as_slice() {
                [k, 3] if *k > 0 => floats
                    .values
                    .chunks_exact(3)
                    .map(Vector3::from_column_slice)
                    .collect(),
                other => {
                    return Err(PyValueError::new_err(format!(
                        "path must have shape (N, 3) with N >= 1, got {}",
                        convert::shape_text(other)
                    )));
                }
            }
        }
        (None, Some(step)) => {
            let grid = workspace.grid(step).map_err(setting("grid"))?;
            if grid.len() > MAX_GRID_POINTS {
                return Err(PyValueError::new_err(format!(
                    "grid {step} gives {} points; at most 1,000,000",
                    grid.len()
                )));
            }
            grid.points().collect()
        }
        (None, None) => {
            if points < 2 {
                return Err(PyValueError::new_err(format!(
                    "points must be at least 2 (got {points})"
                )));
            }
            sim::spiral_path(&workspace, points)
        }
    };
    if trials == Some(0) {
        return Err(PyValueError::new_err("trials must be at least 1 (got 0)"));
    }
    let summary = py.detach(|| -> dscr::Result<SimSummary> {
        let run = sim::simulate(robot, &path, &config, 0)?;
        let trials = match trials {
            None => None,
            Some(n) => Some(sim::simulate_trials(robot, &path, &config, n, &|_| {})?),
        };
        Ok(SimSummary::new(&run, &config, trials.as_ref()))
    });
    let summary = summary.map_err(|e| value_error(&e))?;
    json_to_python(py, &summary)
}

/// The estimation settings shared by `calibrate` and `plan_calibration`.
fn estimates(
    estimate_offsets: bool,
    estimate: &[String],
    motor_angles: bool,
) -> PyResult<CalibrationOptions> {
    let mut offsets = estimate_offsets;
    let mut pulley = false;
    let mut spool = false;
    for name in estimate {
        match name.as_str() {
            "offsets" => offsets = true,
            "pulley-radius" => pulley = true,
            "spool-radius" => spool = true,
            other => {
                return Err(PyValueError::new_err(format!(
                    "estimate: unknown {other:?}; expected offsets, pulley-radius, spool-radius"
                )));
            }
        }
    }
    Ok(CalibrationOptions::default()
        .with_estimate_offsets(offsets)
        .with_estimate_pulley_radius(pulley)
        .with_estimate_spool_radius(spool)
        .with_motor_angles(motor_angles))
}

/// The anchors (and length offsets, pulley and spool radii) from the readings of many poses,
/// as `dscr calibrate`: `lengths` (K, n) readings (m; motor angles in degrees with
/// `motor_angles=True`), `known_positions` (K, 3) (m) with NaN rows for the poses whose
/// position is unknown (None: all unknown). `estimate`: a list of "offsets",
/// "pulley-radius", "spool-radius"; `length_noise` (m, standard deviation of the readings);
/// `huber` (threshold in standard deviations, None for least squares). Raises `ValueError`
/// when the fit fails; runs without the GIL.
#[pyfunction]
#[pyo3(signature = (robot, lengths, known_positions = None, *, estimate_offsets = false,
    estimate = Vec::new(), length_noise = 0.5e-3, huber = None, motor_angles = false))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate(
    py: Python<'_>,
    robot: PyRef<'_, PyRobot>,
    lengths: &Bound<'_, PyAny>,
    known_positions: Option<&Bound<'_, PyAny>>,
    estimate_offsets: bool,
    estimate: Vec<String>,
    length_noise: f64,
    huber: Option<f64>,
    motor_angles: bool,
) -> PyResult<PyCalibration> {
    let nominal = &robot.robot;
    let n = nominal.cable_count();
    let floats = convert::floats(py, lengths, "lengths")?;
    let k = match floats.shape.as_slice() {
        [k, w] if *w == n => *k,
        other => {
            return Err(PyValueError::new_err(format!(
                "lengths must have shape (K, {n}), got {}",
                convert::shape_text(other)
            )));
        }
    };
    let known: Vec<Option<Vector3<f64>>> = match known_positions {
        None => vec![None; k],
        Some(p) => {
            let positions = convert::floats(py, p, "known_positions")?;
            if positions.shape.as_slice() != [k, 3] {
                return Err(PyValueError::new_err(format!(
                    "known_positions must have shape ({k}, 3) like lengths' rows, got {}",
                    convert::shape_text(&positions.shape)
                )));
            }
            let mut known = Vec::with_capacity(k);
            for (row, p) in positions.values.chunks_exact(3).enumerate() {
                known.push(match p.iter().filter(|v| v.is_nan()).count() {
                    3 => None,
                    0 => Some(Vector3::from_column_slice(p)),
                    _ => {
                        return Err(PyValueError::new_err(format!(
                            "known_positions row {row}: give x, y, z all (m) or all NaN (unknown)"
                        )));
                    }
                });
            }
            known
        }
    };
    let measurements: Vec<Measurement> = floats
        .values
        .chunks_exact(n)
        .zip(known)
        .map(|(readings, known_position)| Measurement {
            readings: readings.to_vec(),
            known_position,
        })
        .collect();
    let options = estimates(estimate_offsets, &estimate, motor_angles)?
        .with_length_noise(length_noise)
        .map_err(setting("length_noise"))?
        .with_loss(huber.map_or(Loss::Squared, Loss::Huber))
        .map_err(setting("huber"))?;
    let result = py
        .detach(|| calibration::calibrate(nominal, &measurements, &options))
        .map_err(|e| value_error(&e))?;
    Ok(PyCalibration { result })
}

/// The result of `dscr.calibrate`: the calibrated robot and how far to trust it.
#[pyclass(name = "Calibration", module = "dscr", frozen)]
pub struct PyCalibration {
    result: calibration::Calibration,
}

fn vectors(v: &[Vector3<f64>]) -> Vec<f64> {
    v.iter().flat_map(|a| [a.x, a.y, a.z]).collect()
}

#[pymethods]
impl PyCalibration {
    /// The calibrated robot (estimated anchors and offsets; anchor radius 3 times the largest
    /// anchor standard deviation).
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot::new(self.result.robot.clone())
    }

    /// Estimated anchors, (n, 3) (m).
    #[getter]
    fn anchors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array2(py, vectors(&self.result.anchors), 3)
    }

    /// Standard deviations of the anchor coordinates, (n, 3) (m).
    #[getter]
    fn anchor_std<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array2(py, vectors(&self.result.anchor_std), 3)
    }

    /// Estimated length offsets, (n,) (m); the nominal ones when not estimated.
    #[getter]
    fn length_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.result.length_offsets.clone())
    }

    /// Standard deviations of the length offsets, (n,) (m).
    #[getter]
    fn offset_std<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.result.offset_std.clone())
    }

    /// The estimated poses, (K, 3) (m).
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array2(py, vectors(&self.result.poses), 3)
    }

    /// RMS length residual over all poses and cables (m).
    #[getter]
    fn residual_rms(&self) -> f64 {
        self.result.residual_rms
    }

    /// Each pose's RMS length residual, (K,) (m).
    #[getter]
    fn pose_residuals<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.result.pose_residuals.clone())
    }

    /// Indices (from 0) of the poses judged outliers.
    #[getter]
    fn outliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1_of(py, self.result.outliers.iter().map(|&k| k as i64).collect())
    }

    /// Whether the fit converged.
    #[getter]
    fn converged(&self) -> bool {
        self.result.converged
    }

    /// The report as `dscr calibrate --json` writes it (outliers numbered from 1), without the
    /// CLI's log line numbers.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_python(py, &self.result)
    }

    fn __repr__(&self) -> String {
        format!(
            "Calibration(residual_rms={} m, poses={}, outliers={})",
            dscr::Shortest(self.result.residual_rms),
            self.result.poses.len(),
            self.result.outliers.len()
        )
    }
}

/// The poses to drive to for a calibration, and the reference marks among them (as
/// `dscr calibrate --plan K --marks M`): a dict with `positions` (K, 3) (m), `marks` (K,)
/// bool (measure these poses' positions) and `predicted_fk_ratio` (no unit: the predicted
/// FK error from the calibration's uncertainty over the error of the length noise alone).
#[pyfunction]
#[pyo3(signature = (robot, poses = 30, marks = 3, *, estimate_offsets = false, estimate = Vec::new()))]
pub fn plan_calibration<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    poses: usize,
    marks: usize,
    estimate_offsets: bool,
    estimate: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    if poses < 1 {
        return Err(PyValueError::new_err("poses must be at least 1 (got 0)"));
    }
    if marks > poses {
        return Err(PyValueError::new_err(format!(
            "marks must be at most poses ({poses}): the marks are some of the poses (got {marks})"
        )));
    }
    // A plan for the spool radii is one for a log of motor angles: only they show them.
    let spool = estimate.iter().any(|e| e == "spool-radius");
    let options = estimates(estimate_offsets, &estimate, spool)?;
    let robot = &robot.robot;
    let plan = py
        .detach(|| calibration::plan_calibration_for(robot, poses, marks, &options))
        .map_err(|e| value_error(&e))?;
    let mut is_mark = vec![false; plan.poses.len()];
    for &k in &plan.marks {
        if let Some(m) = is_mark.get_mut(k) {
            *m = true;
        }
    }
    let dict = PyDict::new(py);
    dict.set_item("positions", array2(py, vectors(&plan.poses), 3)?)?;
    dict.set_item("marks", array1_of(py, is_mark))?;
    dict.set_item("predicted_fk_ratio", plan.predicted_fk_ratio)?;
    Ok(dict)
}
