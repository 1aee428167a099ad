//! `dscr.Robot`: the robot model, its inverse kinematics, sensitivity and forward kinematics.

use nalgebra::Vector3;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

use dscr::sensitivity::{self, MapGrid, Norm, ParameterSet};

use crate::convert::{self, Failures, array1, array2, array3, robot_file_error, value_error};
use crate::fk::{self, FkSettings};

/// A suspended cable robot: its anchors (m), cables (pulleys, spools, sag model) and settings,
/// as a robot file describes them. Immutable; every method is safe to call from many threads.
#[pyclass(name = "Robot", module = "dscr", frozen)]
pub struct PyRobot {
    pub robot: dscr::Robot,
}

impl PyRobot {
    pub fn new(robot: dscr::Robot) -> Self {
        Self { robot }
    }
}

/// The parameter sets `params` names: one name, or a list of names.
fn parameter_sets(params: &Bound<'_, PyAny>) -> PyResult<(Vec<ParameterSet>, bool)> {
    let parse = |name: &str| -> PyResult<ParameterSet> {
        name.trim()
            .parse()
            .map_err(|e: dscr::Error| PyValueError::new_err(format!("params: {e}")))
    };
    if let Ok(name) = params.extract::<String>() {
        return Ok((vec![parse(&name)?], true));
    }
    let names: Vec<String> = params.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "params must be a parameter-set name or a list of names",
        )
    })?;
    if names.is_empty() {
        return Err(PyValueError::new_err("params must name at least one set"));
    }
    let mut sets = Vec::new();
    for name in &names {
        let set = parse(name)?;
        if !sets.contains(&set) {
            sets.push(set);
        }
    }
    Ok((sets, false))
}

fn norm(name: &str) -> PyResult<Norm> {
    name.parse()
        .map_err(|e: dscr::Error| PyValueError::new_err(format!("norm: {e}")))
}

#[pymethods]
impl PyRobot {
    /// The built-in ARAS-CAM robot: four anchors at the corners of an 8 m x 6 m rectangle at
    /// z = 0 (m), anchor radius 0.25 m, and its workspace box.
    #[staticmethod]
    fn aras_cam() -> Self {
        Self::new(dscr::robots::aras_cam())
    }

    /// A robot from the text of a robot file (TOML; see docs/robot-file.md). Raises
    /// `dscr.RobotFileError` (a `ValueError`) with `line`, `column` and `key` when the text is
    /// not a valid robot file.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        dscr::Robot::from_toml_str(text)
            .map(Self::new)
            .map_err(|e| robot_file_error(py, &e, text))
    }

    /// A robot from the robot file at `path` (a `str` or `os.PathLike`). Raises `OSError`
    /// when the file cannot be read and `dscr.RobotFileError` when it is not a robot file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            PyOSError::new_err(format!("cannot read robot file {}: {e}", path.display()))
        })?;
        Self::from_toml(py, &text)
    }

    /// A robot with straight cables from its anchors, an (n, 3) array (m), n >= 3.
    #[staticmethod]
    #[pyo3(signature = (anchors, name = ""))]
    fn from_anchors(py: Python<'_>, anchors: &Bound<'_, PyAny>, name: &str) -> PyResult<Self> {
        let floats = convert::floats(py, anchors, "anchors")?;
        let rows: Vec<[f64; 3]> = match floats.shape.as_slice() {
            [_, 3] => floats
                .values
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
            other => {
                return Err(PyValueError::new_err(format!(
                    "anchors must have shape (n, 3), got {}",
                    convert::shape_text(other)
                )));
            }
        };
        dscr::Robot::from_anchors(name, &rows)
            .map(Self::new)
            .map_err(|e| value_error(&e))
    }

    /// The robot's name ("" when it has none).
    #[getter]
    fn name(&self) -> &str {
        self.robot.name()
    }

    /// Number of cables n.
    #[getter]
    fn n_cables(&self) -> usize {
        self.robot.cable_count()
    }

    /// The anchors, an (n, 3) float64 array (m), cable 1 first.
    #[getter]
    fn anchors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values: Vec<f64> = self.robot.anchors().flat_map(|a| [a.x, a.y, a.z]).collect();
        array2(py, values, 3)
    }

    /// Each cable's length offset (m): what the encoder reads minus the model length.
    #[getter]
    fn length_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(
            py,
            self.robot
                .cables()
                .iter()
                .map(|c| c.length_offset)
                .collect(),
        )
    }

    /// The anchor-uncertainty radius R (m) of the robot file, or None.
    #[getter]
    fn anchor_radius(&self) -> Option<f64> {
        self.robot.anchor_radius()
    }

    /// The length tolerance (m) of the robot file, or None.
    #[getter]
    fn length_tolerance(&self) -> Option<f64> {
        self.robot.length_tolerance()
    }

    /// The workspace box `(min, max)`, two (3,) arrays (m): the robot file's, or the default
    /// box under the anchors.
    #[getter]
    fn workspace<'py>(&self, py: Python<'py>) -> (Bound<'py, PyAny>, Bound<'py, PyAny>) {
        let w = self.robot.workspace_or_default();
        (
            array1(py, w.min.iter().copied().collect()),
            array1(py, w.max.iter().copied().collect()),
        )
    }

    /// Whether any cable runs over a pulley.
    #[getter]
    fn has_pulleys(&self) -> bool {
        self.robot.has_pulleys()
    }

    /// Whether every cable has a spool (motor angles are then available).
    #[getter]
    fn has_spools(&self) -> bool {
        self.robot.has_spools()
    }

    /// The robot file's text (TOML), as `dscr robot` prints it; `Robot.from_toml` reads it back.
    fn to_toml(&self) -> String {
        self.robot.to_toml_string()
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, n_cables={})",
            self.robot.name(),
            self.robot.cable_count()
        )
    }

    /// Pickling (and so `multiprocessing`) goes through the robot file's text.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_toml = slf.get_type().getattr("from_toml")?;
        Ok((from_toml, (slf.get().robot.to_toml_string(),)))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyRobot>()
            .is_ok_and(|o| o.get().robot == self.robot)
    }

    /// Inverse kinematics: the cable-length readings (m) at positions `P` (m), through each
    /// cable's model (pulley, length offset). `P` of shape (3,) gives (n,); (N, 3) gives
    /// (N, n), computed in parallel without the GIL. A row the model has no path for is NaN
    /// (with `return_errors=True` the result is `(L, errors)`, `errors` a list of N messages
    /// or None); a single position that fails raises `ValueError`.
    #[pyo3(signature = (P, *, return_errors = false))]
    #[allow(non_snake_case)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        P: &Bound<'py, PyAny>,
        return_errors: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let sag = self.sag_model()?;
        self.rows_through(py, P, "P", return_errors, |robot, p, out| {
            robot.model_readings_into(sag.as_ref(), p, out).map(|_| ())
        })
    }

    /// Motor angles (degrees) at positions `P` (m), for a robot whose cables all have spools;
    /// shapes and failures as `ik`.
    #[pyo3(signature = (P, *, return_errors = false))]
    #[allow(non_snake_case)]
    fn motor_angles<'py>(
        &self,
        py: Python<'py>,
        P: &Bound<'py, PyAny>,
        return_errors: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        // As `dscr ik`: for cables that sag, the angles of the sag model's readings.
        let sag = self.sag_model()?;
        self.rows_through(py, P, "P", return_errors, |robot, p, out| match &sag {
            Some(model) => {
                let pose = model.inverse_kinematics(p)?;
                robot.motor_angles_from_readings_into(pose.readings(), out)
            }
            None => robot.motor_angles_into(p, out),
        })
    }

    /// The cable tensions (N) that hold the platform at positions `P` (m), as
    /// `dscr ik --tensions`: a tuple `(T, feasible)`, `T` of shape (n,) or (N, n) and
    /// `feasible` a bool or an (N,) bool array (every tension within its cable's
    /// `min_tension` and `max_tension`). The minimum 2-norm distribution, whose infeasible
    /// rows are no error (`feasible` False); for cables that sag and stretch the sag model's
    /// tensions at the end effector, where a position no tensions hold is a NaN row. Needs the
    /// robot file's `[platform] mass` (else `ValueError`); failures as `ik`, and with
    /// `return_errors=True` the result is `(T, feasible, errors)`.
    #[pyo3(signature = (P, *, return_errors = false))]
    #[allow(non_snake_case)]
    fn tensions<'py>(
        &self,
        py: Python<'py>,
        P: &Bound<'py, PyAny>,
        return_errors: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let robot = &self.robot;
        robot.gravity_force().map_err(|e| value_error(&e))?;
        let sag = self.sag_model()?;
        let n = robot.cable_count();
        let (view, rows, single) = convert::table(py, P, 3, "P")?;
        let values = view.values()?;
        // Each row: the n tensions, then 1 or 0 for feasible.
        let (out, errors) = py.detach(|| {
            fill_rows(values, 3, n + 1, rows, |p, out| {
                let (tensions, flag) = out.split_at_mut(n);
                let position = Vector3::new(p[0], p[1], p[2]);
                let feasible = robot.model_tensions_into(sag.as_ref(), &position, tensions)?;
                flag.fill(if feasible { 1.0 } else { 0.0 });
                Ok(())
            })
        });
        let mut tensions = Vec::with_capacity(rows * n);
        let mut feasible = Vec::with_capacity(rows);
        for row in out.chunks_exact(n + 1) {
            let (t, flag) = row.split_at(n);
            tensions.extend_from_slice(t);
            feasible.push(flag.first().is_some_and(|&f| f == 1.0));
        }
        let result = finish_rows(py, tensions, n, errors, single, return_errors)?;
        let feasible: Bound<'py, PyAny> = if single {
            pyo3::types::PyBool::new(py, feasible.first().copied().unwrap_or(false))
                .to_owned()
                .into_any()
        } else {
            convert::array1_of(py, feasible)
        };
        let parts = if return_errors {
            let (tensions, errors): (Bound<'py, PyAny>, Bound<'py, PyAny>) = result.extract()?;
            vec![tensions, feasible, errors]
        } else {
            vec![result, feasible]
        };
        Ok(pyo3::types::PyTuple::new(py, parts)?.into_any())
    }

    /// Length readings (m) from motor angles `M` (degrees), (n,) or (N, n), through each
    /// cable's spool; shapes and failures as `ik`.
    #[pyo3(signature = (M, *, return_errors = false))]
    #[allow(non_snake_case)]
    fn readings_from_motor_angles<'py>(
        &self,
        py: Python<'py>,
        M: &Bound<'py, PyAny>,
        return_errors: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.robot.cable_count();
        let (view, rows, single) = convert::table(py, M, n, "M")?;
        let values = view.values()?;
        let robot = &self.robot;
        let (out, errors) = py.detach(|| {
            fill_rows(values, n, n, rows, |angles, out| {
                robot.readings_from_motor_angles_into(angles, out)
            })
        });
        finish_rows(py, out, n, errors, single, return_errors)
    }

    /// Forward kinematics: end-effector positions (m) from cable-length readings `L` (m),
    /// (n,) or (N, n), solved in parallel without the GIL; returns an `FkSolution` (always a
    /// batch: N = 1 for a single row). `method` is one of "conventional", "least-squares",
    /// "nonlinear", "geometric", "sag" (cables that sag and stretch: the robot file's
    /// `[platform]` and cable materials); the options are the CLI's: `anchor_radius` (m),
    /// `length_tolerance` (m), `condition_limit` (no unit, default 100), `tolerance` (m,
    /// geometric centroid accuracy), `home_correction` (geometric), `max_iterations`
    /// (nonlinear), `check_equilibria` (sag: solve again from six starts, warning
    /// `other-equilibrium` when one finds another). `motor_angles=True` reads `L` as motor angles (degrees). A row that cannot
    /// be solved (or does not converge) is a NaN position with its message in `errors`.
    #[pyo3(signature = (L, method = "nonlinear", *, anchor_radius = None, length_tolerance = None,
        condition_limit = dscr::fk::DEFAULT_CONDITION_LIMIT, tolerance = None,
        home_correction = true, max_iterations = None, check_equilibria = false,
        motor_angles = false))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn fk(
        &self,
        py: Python<'_>,
        L: &Bound<'_, PyAny>,
        method: &str,
        anchor_radius: Option<f64>,
        length_tolerance: Option<f64>,
        condition_limit: f64,
        tolerance: Option<f64>,
        home_correction: bool,
        max_iterations: Option<u32>,
        check_equilibria: bool,
        motor_angles: bool,
    ) -> PyResult<fk::PyFkSolution> {
        let settings = FkSettings {
            method,
            anchor_radius,
            length_tolerance,
            condition_limit,
            tolerance,
            home_correction,
            max_iterations,
            check_equilibria,
        };
        let solver = fk::solver(&self.robot, &settings)?;
        let n = self.robot.cable_count();
        let (view, rows, _) = convert::table(py, L, n, "L")?;
        let (converted, failures);
        let values = if motor_angles {
            (converted, failures) = self.readings(py, view.values()?, rows)?;
            &converted
        } else {
            failures = Vec::new();
            view.values()?
        };
        let mut columns = py.detach(|| fk::solve_parallel(solver.as_ref(), values, n));
        columns.fail(failures);
        Ok(fk::PyFkSolution::new(columns, solver.method()))
    }

    /// The kinematic-sensitivity index sigma (m per unit parameter error, THEORY.md eqs. 5-12)
    /// at positions `P` (m), (3,) or (N, 3): the largest first-order position error that unit
    /// errors of the parameter set `params` cause, measured by `norm` ("inf" or "2") on the
    /// parameters. `params`: "lengths", "anchor-x", "anchor-y", "anchor-z", "anchors", "all",
    /// "pulley-radius"; a list of names gives a dict of arrays by name. A position that fails
    /// is NaN (with `return_errors=True` the result is `(sigma, errors)`); a single position
    /// that fails raises `ValueError`. With `anchor_bound` and `length_bound` (m) it is the worst-case error (m) for
    /// errors within those bounds (`pulley_radius_bound`, m, for the pulley radii) instead.
    #[pyo3(signature = (P, params = None, norm = "inf", *, anchor_bound = None,
        length_bound = None, pulley_radius_bound = None, return_errors = false))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn sensitivity<'py>(
        &self,
        py: Python<'py>,
        P: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
        norm: &str,
        anchor_bound: Option<f64>,
        length_bound: Option<f64>,
        pulley_radius_bound: Option<f64>,
        return_errors: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (sets, single_set) = match params {
            Some(p) => parameter_sets(p)?,
            None => (vec![ParameterSet::All], true),
        };
        let norm = self::norm(norm)?;
        for set in &sets {
            set.check_for(&self.robot)
                .map_err(|e| PyValueError::new_err(format!("params: {e}")))?;
        }
        let bounds = match (anchor_bound, length_bound) {
            (None, None) => None,
            (Some(a), Some(l)) => {
                let r = pulley_radius_bound.unwrap_or(sensitivity::DEFAULT_PULLEY_RADIUS_BOUND);
                for (name, v) in [
                    ("anchor_bound", a),
                    ("length_bound", l),
                    ("pulley_radius_bound", r),
                ] {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(PyValueError::new_err(format!(
                            "{name} must be a finite length >= 0 (got {v})"
                        )));
                    }
                }
                Some(per_parameter(&self.robot, a, l, r))
            }
            _ => {
                return Err(PyValueError::new_err(
                    "anchor_bound and length_bound go together: give both or neither",
                ));
            }
        };
        let (view, rows, single) = convert::table(py, P, 3, "P")?;
        let values = view.values()?;
        let robot = &self.robot;
        let results: Vec<(Vec<f64>, Failures)> = py.detach(|| {
            sets.iter()
                .map(|&set| {
                    fill_rows(values, 3, 1, rows, |p, out| {
                        let p = Vector3::new(p[0], p[1], p[2]);
                        let sigma = match &bounds {
                            None => sensitivity::sensitivity(robot, &p, set, norm),
                            Some(b) => sensitivity::worst_case_error(robot, &p, set, b, norm),
                        }?;
                        out.fill(sigma);
                        Ok(())
                    })
                })
                .collect()
        });
        // A row's message is its first set's that failed, as `dscr sensitivity` reports it.
        let mut errors: Vec<Option<String>> = vec![None; rows];
        for (_, failures) in &results {
            for (k, message) in failures {
                if let Some(e @ None) = errors.get_mut(*k) {
                    *e = Some(message.clone());
                }
            }
        }
        if single && let Some(Some(message)) = errors.first() {
            return Err(PyValueError::new_err(message.clone()));
        }
        let to_py = |v: Vec<f64>| -> PyResult<Bound<'py, PyAny>> {
            if single {
                Ok(v.first()
                    .copied()
                    .unwrap_or(f64::NAN)
                    .into_pyobject(py)?
                    .into_any())
            } else {
                Ok(array1(py, v))
            }
        };
        let result = if single_set {
            let first = results.into_iter().next().map(|r| r.0).unwrap_or_default();
            to_py(first)?
        } else {
            let dict = PyDict::new(py);
            for (set, (v, _)) in sets.iter().zip(results) {
                dict.set_item(set.name(), to_py(v)?)?;
            }
            dict.into_any()
        };
        if !return_errors {
            return Ok(result);
        }
        Ok((result, PyList::new(py, errors)?)
            .into_pyobject(py)?
            .into_any())
    }

    /// A workspace map of the sensitivity index (as `dscr sensitivity --map`): a dict with
    /// `xs`, `ys`, `heights` (m, 1-D) and `sigma`, a (len(heights), len(ys), len(xs)) array.
    /// Defaults: four heights over the workspace's z range, a step (m) of 1/140 of its x
    /// extent.
    #[pyo3(signature = (params = "all", norm = "inf", *, heights = None, step = None))]
    fn sensitivity_map<'py>(
        &self,
        py: Python<'py>,
        params: &str,
        norm: &str,
        heights: Option<Vec<f64>>,
        step: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let set: ParameterSet = params
            .trim()
            .parse()
            .map_err(|e: dscr::Error| PyValueError::new_err(format!("params: {e}")))?;
        let norm = self::norm(norm)?;
        let workspace = self.robot.workspace_or_default();
        let heights = heights.unwrap_or_else(|| MapGrid::default_heights(&workspace));
        for &z in &heights {
            convert::finite(z, "heights")?;
        }
        let step = step.unwrap_or_else(|| MapGrid::default_step(&workspace));
        let grid = MapGrid::new(&workspace, heights, step)
            .map_err(|e| PyValueError::new_err(format!("step: {e}")))?;
        let robot = &self.robot;
        let map = py
            .detach(|| {
                sensitivity::sensitivity_map(
                    robot,
                    set,
                    norm,
                    &grid.xs,
                    &grid.ys,
                    &grid.heights,
                    &|_| {},
                )
            })
            .map_err(|e| value_error(&e))?;
        let shape = (map.heights.len(), map.ys.len(), map.xs.len());
        let dict = PyDict::new(py);
        dict.set_item("xs", array1(py, map.xs))?;
        dict.set_item("ys", array1(py, map.ys))?;
        dict.set_item("heights", array1(py, map.heights))?;
        dict.set_item("sigma", array3(py, map.values, shape)?)?;
        Ok(dict.into_any())
    }
}

impl PyRobot {
    /// Length readings (m) from `rows` rows of motor angles (degrees), and the rows whose
    /// angles have no length with their messages: those rows are NaN, so they fail in the
    /// solve too, and the caller reports them with the motor-angle message.
    pub fn readings(
        &self,
        py: Python<'_>,
        angles: &[f64],
        rows: usize,
    ) -> PyResult<(Vec<f64>, Failures)> {
        if let Some(cable) = self.robot.cables().iter().position(|c| c.spool.is_none()) {
            return Err(PyValueError::new_err(format!(
                "motor_angles=True, but {}",
                dscr::Error::NoSpool { cable: cable + 1 }
            )));
        }
        let n = self.robot.cable_count();
        let robot = &self.robot;
        Ok(py.detach(|| {
            fill_rows(angles, n, n, rows, |a, out| {
                robot.readings_from_motor_angles_into(a, out)
            })
        }))
    }

    /// The robot's sag model ([`dscr::sag::SagModel::for_robot`]), `None` for straight cables:
    /// what `ik`, `motor_angles` and `tensions` go through, as `dscr ik` does.
    fn sag_model(&self) -> PyResult<Option<dscr::sag::SagModel>> {
        dscr::sag::SagModel::for_robot(&self.robot).map_err(|e| value_error(&e))
    }
    /// Positions `P` (m) through `f`, which fills one row of n values per position.
    fn rows_through<'py>(
        &self,
        py: Python<'py>,
        positions: &Bound<'py, PyAny>,
        name: &str,
        return_errors: bool,
        f: impl Fn(&dscr::Robot, &Vector3<f64>, &mut [f64]) -> dscr::Result<()> + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.robot.cable_count();
        let (view, rows, single) = convert::table(py, positions, 3, name)?;
        let values = view.values()?;
        let robot = &self.robot;
        let (out, errors) = py.detach(|| {
            fill_rows(values, 3, n, rows, |p, out| {
                f(robot, &Vector3::new(p[0], p[1], p[2]), out)
            })
        });
        finish_rows(py, out, n, errors, single, return_errors)
    }
}

/// Rows of `width` inputs to rows of `n` outputs through `f`, in parallel: a row that fails is
/// NaN, and listed with its message (row index, message), in order.
pub fn fill_rows(
    inputs: &[f64],
    width: usize,
    n: usize,
    rows: usize,
    f: impl Fn(&[f64], &mut [f64]) -> dscr::Result<()> + Sync,
) -> (Vec<f64>, Failures) {
    // Rows go to the threads in blocks: per row, rayon's bookkeeping would cost as much as
    // a row of `ik`.
    const BLOCK: usize = 1024;
    let mut out = vec![0.0; rows * n];
    if n == 0 || width == 0 {
        return (out, Vec::new());
    }
    let failures = out
        .par_chunks_mut(n * BLOCK)
        .zip(inputs.par_chunks(width * BLOCK))
        .enumerate()
        .flat_map_iter(|(b, (rows, inputs))| {
            let mut failed = Vec::new();
            for (k, (row, input)) in rows.chunks_mut(n).zip(inputs.chunks(width)).enumerate() {
                if let Err(e) = f(input, row) {
                    row.fill(f64::NAN);
                    failed.push((b * BLOCK + k, e.to_string()));
                }
            }
            failed
        })
        .collect();
    (out, failures)
}

/// The Python result of [`fill_rows`]: (n,) for a single row (raising its error), (N, n)
/// otherwise, with the list of N messages or None when `return_errors`.
fn finish_rows<'py>(
    py: Python<'py>,
    out: Vec<f64>,
    n: usize,
    failures: Failures,
    single: bool,
    return_errors: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if single && !return_errors {
        if let Some((_, message)) = failures.into_iter().next() {
            return Err(PyValueError::new_err(message));
        }
        return Ok(array1(py, out));
    }
    let rows = out.len().checked_div(n).unwrap_or(0);
    let array = if single {
        array1(py, out)
    } else {
        array2(py, out, n)?
    };
    if !return_errors {
        return Ok(array);
    }
    let mut errors: Vec<Option<String>> = vec![None; rows];
    for (k, message) in failures {
        if let Some(e) = errors.get_mut(k) {
            *e = Some(message);
        }
    }
    let list = PyList::new(py, errors)?;
    Ok((array, list).into_pyobject(py)?.into_any())
}

/// One bound per parameter of `robot` (m), in the library's order: x, y, z, l of each cable,
/// then with pulleys r of each cable (as `dscr sensitivity --anchor-bound --length-bound`).
fn per_parameter(robot: &dscr::Robot, anchor: f64, length: f64, pulley_radius: f64) -> Vec<f64> {
    let n = robot.cable_count();
    let radii = if robot.has_pulleys() { n } else { 0 };
    (0..n)
        .flat_map(|_| [anchor, anchor, anchor, length])
        .chain(std::iter::repeat_n(pulley_radius, radii))
        .collect()
}
