//! The Python module `dscr`: the library's kinematics from NumPy (see `docs/python.md`).
//!
//! Arrays in, arrays out: every batch converts its input once to a contiguous float64 buffer,
//! releases the GIL and loops in Rust (in parallel with rayon where the CLI does). Nothing a
//! caller passes panics: shapes, dtypes and values are checked and refused with a
//! `ValueError` or `TypeError` naming the argument, and a row that fails in a batch is a NaN
//! row with its message.

#![deny(missing_docs)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod analysis;
mod convert;
mod fk;
mod robot;

use pyo3::prelude::*;

pyo3::create_exception!(
    dscr,
    RobotFileError,
    pyo3::exceptions::PyValueError,
    "A robot file that cannot be read: `line` and `column` (from 1; 0 when unknown) say \
     where, `key` names the key there when known."
);

/// Kinematics of suspended cable robots: inverse and forward kinematics, sensitivity,
/// simulation and calibration, in metres, on NumPy arrays.
#[pymodule(name = "dscr")]
fn dscr_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("RobotFileError", m.py().get_type::<RobotFileError>())?;
    m.add("METHODS", dscr::fk::Method::ALL.map(|m| m.name()).to_vec())?;
    m.add("WARNING_CODES", fk::warning_codes())?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<fk::PyFkSolution>()?;
    m.add_class::<fk::PyTracker>()?;
    m.add_class::<analysis::PyCalibration>()?;
    m.add_function(wrap_pyfunction!(analysis::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::plan_calibration, m)?)?;
    Ok(())
}
