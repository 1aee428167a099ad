//! Forward kinematics from Python: the settings of `Robot.fk`, the batch loop (in parallel,
//! without the GIL) and its columns, `dscr.FkSolution` and `dscr.Tracker`.

use dscr::fk::{FkOptions, FkSolution, ForwardKinematics, Method, Warnings};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

use crate::convert::{self, Failures, array1, array1_of, array2};
use crate::robot::PyRobot;

/// Rows solved per parallel task: large enough that the task overhead vanishes, small enough
/// that the two halves of a batch balance.
const BLOCK_ROWS: usize = 4096;

/// The codes a solution's warnings can have, in the order the library lists them.
pub fn warning_codes() -> Vec<&'static str> {
    dscr::fk::Warning::ALL.iter().map(|w| w.code()).collect()
}

/// The keyword options of `Robot.fk` and `Tracker`, as the CLI's `fk` flags.
pub struct FkSettings<'a> {
    pub method: &'a str,
    pub anchor_radius: Option<f64>,
    pub length_tolerance: Option<f64>,
    pub condition_limit: f64,
    pub tolerance: Option<f64>,
    pub home_correction: bool,
    pub max_iterations: Option<u32>,
    pub check_equilibria: bool,
}

/// An option the library refused, named by its keyword: the library's setting names are the
/// keywords'.
fn option_error(error: dscr::Error) -> PyErr {
    match error {
        dscr::Error::OutOfRangeSetting {
            key,
            value,
            requirement,
        } => PyValueError::new_err(format!(
            "{key} must be {requirement} (got {})",
            dscr::Shortest(value)
        )),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// The solver `settings` ask for on `robot` ([`Method::solver`], as `dscr fk` builds it).
pub fn solver(
    robot: &dscr::Robot,
    settings: &FkSettings<'_>,
) -> PyResult<Box<dyn ForwardKinematics>> {
    let method: Method = settings
        .method
        .parse()
        .map_err(|e: dscr::Error| PyValueError::new_err(format!("method: {e}")))?;
    let mut options = FkOptions::for_robot(robot);
    if let Some(r) = settings.anchor_radius {
        options = options.with_anchor_radius(r).map_err(option_error)?;
    }
    if let Some(t) = settings.length_tolerance {
        options = options.with_length_tolerance(t).map_err(option_error)?;
    }
    options = options
        .with_condition_limit(settings.condition_limit)
        .map_err(option_error)?;
    if let Some(t) = settings.tolerance {
        options = options.with_tolerance(t).map_err(option_error)?;
    }
    if let Some(k) = settings.max_iterations {
        options = options.with_max_iterations(k).map_err(option_error)?;
    }
    let options = options
        .with_home_correction(settings.home_correction)
        .with_equilibrium_check(settings.check_equilibria);
    method.solver(robot, options).map_err(|e| {
        PyValueError::new_err(format!("method {method} cannot be used on this robot: {e}"))
    })
}

/// The results of a batch, column by column.
#[derive(Default)]
pub struct Columns {
    positions: Vec<f64>,
    residual_rms: Vec<f64>,
    residual_max: Vec<f64>,
    condition: Vec<f64>,
    iterations: Vec<u32>,
    converged: Vec<bool>,
    warnings: Vec<Warnings>,
    errors: Vec<Option<String>>,
    /// The geometric method's region: volume (m^3), box min and max (m, 3 a row), max_error
    /// and model_error (m). Empty for the other methods.
    volume: Vec<f64>,
    box_min: Vec<f64>,
    box_max: Vec<f64>,
    max_error: Vec<f64>,
    model_error: Vec<f64>,
}

impl Columns {
    fn with_capacity(rows: usize, geometric: bool) -> Self {
        let region = if geometric { rows } else { 0 };
        Self {
            positions: Vec::with_capacity(3 * rows),
            residual_rms: Vec::with_capacity(rows),
            residual_max: Vec::with_capacity(rows),
            condition: Vec::with_capacity(rows),
            iterations: Vec::with_capacity(rows),
            converged: Vec::with_capacity(rows),
            warnings: Vec::with_capacity(rows),
            errors: Vec::with_capacity(rows),
            volume: Vec::with_capacity(region),
            box_min: Vec::with_capacity(3 * region),
            box_max: Vec::with_capacity(3 * region),
            max_error: Vec::with_capacity(region),
            model_error: Vec::with_capacity(region),
        }
    }

    /// One row: the solution, or NaN and the message of a solve that failed or did not
    /// converge (whose diagnostics are kept), as `dscr fk` reports it.
    fn push(&mut self, result: dscr::Result<FkSolution>, geometric: bool) {
        const NAN3: [f64; 3] = [f64::NAN; 3];
        match result {
            Ok(s) => {
                let error = s.check_converged().err().map(|e| e.to_string());
                if error.is_some() {
                    self.positions.extend(NAN3);
                } else {
                    self.positions.extend(s.position.iter());
                }
                self.residual_rms.push(s.residual_rms);
                self.residual_max.push(s.residual_max);
                self.condition.push(s.condition);
                self.iterations.push(s.iterations);
                self.converged.push(s.converged);
                self.warnings.push(s.warnings);
                self.errors.push(error);
                if geometric {
                    match s.region {
                        Some(r) => {
                            self.volume.push(r.volume);
                            self.box_min.extend(r.min.iter());
                            self.box_max.extend(r.max.iter());
                            self.max_error.push(r.max_distance);
                            self.model_error.push(r.model_error);
                        }
                        None => self.push_no_region(),
                    }
                }
            }
            Err(e) => self.push_failed(e.to_string(), geometric),
        }
    }

    /// A row with no solution: NaN, no iterations, and `message`.
    fn push_failed(&mut self, message: String, geometric: bool) {
        self.positions.extend([f64::NAN; 3]);
        self.residual_rms.push(f64::NAN);
        self.residual_max.push(f64::NAN);
        self.condition.push(f64::NAN);
        self.iterations.push(0);
        self.converged.push(false);
        self.warnings.push(Warnings::NONE);
        self.errors.push(Some(message));
        if geometric {
            self.push_no_region();
        }
    }

    /// Rows whose readings could not be made (motor angles without a length): their message
    /// replaces the solve's, whose NaN readings failed.
    pub fn fail(&mut self, failures: Failures) {
        for (k, message) in failures {
            if let Some(error) = self.errors.get_mut(k) {
                *error = Some(message);
            }
        }
    }

    fn push_no_region(&mut self) {
        self.volume.push(f64::NAN);
        self.box_min.extend([f64::NAN; 3]);
        self.box_max.extend([f64::NAN; 3]);
        self.max_error.push(f64::NAN);
        self.model_error.push(f64::NAN);
    }

    fn append(&mut self, mut other: Columns) {
        self.positions.append(&mut other.positions);
        self.residual_rms.append(&mut other.residual_rms);
        self.residual_max.append(&mut other.residual_max);
        self.condition.append(&mut other.condition);
        self.iterations.append(&mut other.iterations);
        self.converged.append(&mut other.converged);
        self.warnings.append(&mut other.warnings);
        self.errors.append(&mut other.errors);
        self.volume.append(&mut other.volume);
        self.box_min.append(&mut other.box_min);
        self.box_max.append(&mut other.box_max);
        self.max_error.append(&mut other.max_error);
        self.model_error.append(&mut other.model_error);
    }
}

/// Every row of `readings` (`n` a row) solved by `solver`, in parallel blocks.
pub fn solve_parallel(solver: &dyn ForwardKinematics, readings: &[f64], n: usize) -> Columns {
    let geometric = solver.method() == Method::Geometric;
    let rows = readings.len().checked_div(n).unwrap_or(0);
    let blocks: Vec<Columns> = readings
        .par_chunks((n * BLOCK_ROWS).max(1))
        .map(|block| {
            let mut columns = Columns::with_capacity(block.len() / n.max(1), geometric);
            for row in block.chunks_exact(n.max(1)) {
                columns.push(solver.solve(row), geometric);
            }
            columns
        })
        .collect();
    let mut all = Columns::with_capacity(rows, geometric);
    for block in blocks {
        all.append(block);
    }
    all
}

/// Every row of `readings` (`n` a row) through `tracker`, in order: each sample warm-started
/// from the ones before, as `dscr track` solves a stream. The rows of `unread` (whose motor
/// angles gave no readings) fail with their message without reaching the tracker, which
/// keeps its warm start, as in `dscr track`.
fn solve_tracked(
    tracker: &mut dscr::fk::Tracker,
    readings: &[f64],
    n: usize,
    geometric: bool,
    unread: Failures,
) -> Columns {
    let rows = readings.len().checked_div(n).unwrap_or(0);
    let mut columns = Columns::with_capacity(rows, geometric);
    let mut unread = unread.into_iter().peekable();
    for (k, row) in readings.chunks_exact(n.max(1)).enumerate() {
        match unread.next_if(|(j, _)| *j == k) {
            Some((_, message)) => columns.push_failed(message, geometric),
            None => columns.push(tracker.update(row), geometric),
        }
    }
    columns
}

/// The result of `Robot.fk` or `Tracker.track` for N rows of readings. Every array has one
/// entry (or row) per input row; a row that failed has a NaN position and its message in
/// `errors`.
#[pyclass(name = "FkSolution", module = "dscr", frozen)]
pub struct PyFkSolution {
    method: Method,
    rows: usize,
    columns: Columns,
}

impl PyFkSolution {
    pub fn new(columns: Columns, method: Method) -> Self {
        Self {
            method,
            rows: columns.errors.len(),
            columns,
        }
    }

    fn region<'py>(
        &self,
        py: Python<'py>,
        column: &[f64],
        width: usize,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        if self.method != Method::Geometric {
            return Ok(None);
        }
        Ok(Some(if width == 1 {
            array1(py, column.to_vec())
        } else {
            array2(py, column.to_vec(), width)?
        }))
    }
}

#[pymethods]
impl PyFkSolution {
    /// The method that solved the rows ("nonlinear", ...).
    #[getter]
    fn method(&self) -> &'static str {
        self.method.name()
    }

    /// Estimated end-effector positions, (N, 3) float64 (m); NaN rows where `errors` has a
    /// message.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array2(py, self.columns.positions.clone(), 3)
    }

    /// RMS length residual over the cables at the solution, (N,) (m).
    #[getter]
    fn residual_rms<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.columns.residual_rms.clone())
    }

    /// Largest absolute length residual, (N,) (m).
    #[getter]
    fn residual_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.columns.residual_max.clone())
    }

    /// Condition number of the cable directions at the solution, (N,) (no unit; inf at a
    /// singularity, NaN for a failed row).
    #[getter]
    fn condition<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.columns.condition.clone())
    }

    /// Iterations of an iterative method (0 for a closed form), (N,) uint32.
    #[getter]
    fn iterations<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1_of(py, self.columns.iterations.clone())
    }

    /// Whether the method met its tolerance, (N,) bool (False for a failed row).
    #[getter]
    fn converged<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1_of(py, self.columns.converged.clone())
    }

    /// Whether each row was solved, (N,) bool: `errors[i] is None`.
    #[getter]
    fn ok<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1_of(
            py,
            self.columns.errors.iter().map(Option::is_none).collect(),
        )
    }

    /// The warnings of each row: a list of N lists of codes (`dscr.WARNING_CODES`), built on
    /// each access.
    #[getter]
    fn warnings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let rows: Vec<Vec<&'static str>> = self
            .columns
            .warnings
            .iter()
            .map(|w| w.iter().map(|w| w.code()).collect())
            .collect();
        PyList::new(py, rows)
    }

    /// The message of each row that failed, None for the rows solved: a list of N, built on
    /// each access.
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, &self.columns.errors)
    }

    /// (N,) bool: whether each row carries the warning `code` (one of `dscr.WARNING_CODES`).
    fn has_warning<'py>(&self, py: Python<'py>, code: &str) -> PyResult<Bound<'py, PyAny>> {
        let codes = warning_codes();
        if !codes.contains(&code) {
            return Err(PyValueError::new_err(format!(
                "code must be one of {} (got {code:?})",
                codes.join(", ")
            )));
        }
        Ok(array1_of(
            py,
            self.columns
                .warnings
                .iter()
                .map(|w| w.iter().any(|w| w.code() == code))
                .collect(),
        ))
    }

    /// `geometric` only (None otherwise): the volume of the feasible region, (N,) (m^3).
    #[getter]
    fn volume<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.region(py, &self.columns.volume, 1)
    }

    /// `geometric` only: lower corner of the region's guaranteed bounding box, (N, 3) (m).
    #[getter]
    fn box_min<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.region(py, &self.columns.box_min, 3)
    }

    /// `geometric` only: upper corner of the region's guaranteed bounding box, (N, 3) (m).
    #[getter]
    fn box_max<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.region(py, &self.columns.box_max, 3)
    }

    /// `geometric` only: guaranteed bound on the distance from the estimate to any point of
    /// the region, (N,) (m).
    #[getter]
    fn max_error<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.region(py, &self.columns.max_error, 1)
    }

    /// `geometric` only: bound on the straight-shell model's distance from the pulley
    /// model, (N,) (m); 0 without pulleys.
    #[getter]
    fn model_error<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.region(py, &self.columns.model_error, 1)
    }

    fn __len__(&self) -> usize {
        self.rows
    }

    fn __repr__(&self) -> String {
        let failed = self.columns.errors.iter().filter(|e| e.is_some()).count();
        format!(
            "FkSolution(method={:?}, rows={}, failed={failed})",
            self.method.name(),
            self.rows
        )
    }
}

/// Forward kinematics on a stream of readings, each sample warm-started from the previous
/// ones (as `dscr track`). Options as `Robot.fk`.
#[pyclass(name = "Tracker", module = "dscr")]
pub struct PyTracker {
    tracker: dscr::fk::Tracker,
    method: Method,
    n: usize,
    /// The robot, when the samples are motor angles (degrees) to turn into readings.
    motor_angles: Option<PyRobot>,
}

impl PyTracker {
    /// The length readings (m) of `rows` samples of `values`: as they are, or through the
    /// spools from motor angles.
    fn readings(
        &self,
        py: Python<'_>,
        values: &[f64],
        rows: usize,
    ) -> PyResult<(Vec<f64>, Failures)> {
        match &self.motor_angles {
            Some(robot) => robot.readings(py, values, rows),
            None => Ok((values.to_vec(), Vec::new())),
        }
    }
}

#[pymethods]
impl PyTracker {
    #[new]
    #[pyo3(signature = (robot, method = "nonlinear", *, anchor_radius = None,
        length_tolerance = None, condition_limit = dscr::fk::DEFAULT_CONDITION_LIMIT,
        tolerance = None, home_correction = true, max_iterations = None, check_equilibria = false,
        motor_angles = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: PyRef<'_, PyRobot>,
        method: &str,
        anchor_radius: Option<f64>,
        length_tolerance: Option<f64>,
        condition_limit: f64,
        tolerance: Option<f64>,
        home_correction: bool,
        max_iterations: Option<u32>,
        check_equilibria: bool,
        motor_angles: bool,
    ) -> PyResult<Self> {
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
        let solver = solver(&robot.robot, &settings)?;
        let method = solver.method();
        if motor_angles && !robot.robot.has_spools() {
            let cable = robot.robot.cables().iter().position(|c| c.spool.is_none());
            return Err(PyValueError::new_err(format!(
                "motor_angles=True, but {}",
                dscr::Error::NoSpool {
                    cable: cable.unwrap_or(0) + 1
                }
            )));
        }
        Ok(Self {
            tracker: dscr::fk::Tracker::new(solver),
            method,
            n: robot.robot.cable_count(),
            motor_angles: motor_angles.then(|| PyRobot::new(robot.robot.clone())),
        })
    }

    /// The next sample: `lengths_row` (n,) readings (m; motor angles in degrees when the
    /// tracker was made with `motor_angles=True`). Returns a dict: `position` (3,) (m,
    /// NaN when it failed), `residual_rms`, `residual_max` (m), `condition`, `iterations`,
    /// `converged`, `warnings` (codes), `error` (message or None), and for `geometric`
    /// `volume` (m^3), `box_min`, `box_max` (m), `max_error`, `model_error` (m). A sample
    /// that fails does not raise; the next one starts afresh.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        lengths_row: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let floats = convert::floats(py, lengths_row, "lengths_row")?;
        if floats.shape.as_slice() != [self.n] {
            return Err(PyValueError::new_err(format!(
                "lengths_row must have shape ({},), got {}",
                self.n,
                convert::shape_text(&floats.shape)
            )));
        }
        let geometric = self.method == Method::Geometric;
        let (readings, unread) = self.readings(py, &floats.values, 1)?;
        let c = solve_tracked(&mut self.tracker, &readings, self.n, geometric, unread);
        let dict = PyDict::new(py);
        dict.set_item("position", array1(py, c.positions.clone()))?;
        let first = |v: &[f64]| v.first().copied().unwrap_or(f64::NAN);
        dict.set_item("residual_rms", first(&c.residual_rms))?;
        dict.set_item("residual_max", first(&c.residual_max))?;
        dict.set_item("condition", first(&c.condition))?;
        dict.set_item("iterations", c.iterations.first().copied().unwrap_or(0))?;
        dict.set_item("converged", c.converged.first().copied().unwrap_or(false))?;
        let codes: Vec<&str> = c
            .warnings
            .first()
            .map(|w| w.iter().map(|w| w.code()).collect())
            .unwrap_or_default();
        dict.set_item("warnings", codes)?;
        dict.set_item("error", c.errors.first().cloned().flatten())?;
        if geometric {
            dict.set_item("volume", first(&c.volume))?;
            dict.set_item("box_min", array1(py, c.box_min.clone()))?;
            dict.set_item("box_max", array1(py, c.box_max.clone()))?;
            dict.set_item("max_error", first(&c.max_error))?;
            dict.set_item("model_error", first(&c.model_error))?;
        }
        Ok(dict)
    }

    /// Every row of `L` (N, n) (m) in order, as a stream (without the GIL); an `FkSolution`.
    #[allow(non_snake_case)]
    fn track(&mut self, py: Python<'_>, L: &Bound<'_, PyAny>) -> PyResult<PyFkSolution> {
        let (view, rows, _) = convert::table(py, L, self.n, "L")?;
        let (converted, failures);
        let values = match self.motor_angles {
            Some(_) => {
                (converted, failures) = self.readings(py, view.values()?, rows)?;
                &converted
            }
            None => {
                failures = Vec::new();
                view.values()?
            }
        };
        let geometric = self.method == Method::Geometric;
        let n = self.n;
        let tracker = &mut self.tracker;
        let columns = py.detach(|| solve_tracked(tracker, values, n, geometric, failures));
        Ok(PyFkSolution::new(columns, self.method))
    }

    /// Forgets the previous samples: the next one starts afresh.
    fn reset(&mut self) {
        self.tracker.reset();
    }

    /// The method ("nonlinear", ...).
    #[getter]
    fn method(&self) -> &'static str {
        self.method.name()
    }
}
