//! Arrays and errors across the boundary: whatever a caller passes becomes a contiguous
//! float64 buffer or a Python exception naming the argument; library errors become Python
//! exceptions.

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::RobotFileError;

/// The rows of a batch that failed, in order: (row index from 0, message).
pub type Failures = Vec<(usize, String)>;

/// Numbers from Python, copied into Rust: their values in C order and the array's shape.
pub struct Floats {
    pub values: Vec<f64>,
    pub shape: Vec<usize>,
}

/// Numbers from Python read in place: a contiguous float64 array (the caller's own when it
/// already is one, else NumPy's converted copy) borrowed read-only, and its shape.
pub struct View<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
    pub shape: Vec<usize>,
}

impl View<'_> {
    /// The values in C order. The batch loops read them without the GIL: a caller that
    /// writes to the same array from another thread during the call gets undefined numbers
    /// in the rows it changes.
    pub fn values(&self) -> PyResult<&[f64]> {
        self.array
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("cannot read the array: {e}")))
    }
}

/// `obj` (any array-like: a list, a tuple, an array of any numeric dtype, non-contiguous)
/// as a contiguous float64 array, through `numpy.ascontiguousarray` (which returns a
/// contiguous float64 array itself); a `TypeError` naming `name` when NumPy cannot read it
/// as numbers.
pub fn view<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>, name: &str) -> PyResult<View<'py>> {
    let numpy = py.import("numpy")?;
    let unreadable = |e: PyErr| {
        PyTypeError::new_err(format!(
            "{name} must be an array of numbers (float64 or convertible to it): {e}"
        ))
    };
    let array = numpy.call_method1("asarray", (obj,)).map_err(unreadable)?;
    // NumPy would drop the imaginary part with a warning: a complex position is a mistake.
    if array
        .getattr("dtype")?
        .getattr("kind")?
        .extract::<String>()?
        == "c"
    {
        return Err(PyTypeError::new_err(format!(
            "{name} must be real numbers, not complex"
        )));
    }
    let array = numpy
        .call_method1("ascontiguousarray", (array, numpy.getattr("float64")?))
        .map_err(unreadable)?;
    let array = array
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be an array of numbers")))?;
    let shape = array.shape().to_vec();
    let array = array
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("{name} cannot be read: {e}")))?;
    Ok(View { array, shape })
}

/// [`view`] copied into Rust.
pub fn floats(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Floats> {
    let view = view(py, obj, name)?;
    let values = view.values()?.to_vec();
    Ok(Floats {
        values,
        shape: view.shape,
    })
}

/// The shape as Python prints it: `(3,)`, `(2, 4)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// Rows of `width` values: `(width,)` is one row (`single` true), `(N, width)` is N rows.
/// Anything else is a `ValueError` naming `name`, the expected and the actual shape.
pub fn rows(shape: &[usize], width: usize, name: &str) -> PyResult<(usize, bool)> {
    match shape {
        [w] if *w == width => Ok((1, true)),
        [n, w] if *w == width => Ok((*n, false)),
        other => Err(PyValueError::new_err(format!(
            "{name} must have shape ({width},) or (N, {width}), got {}",
            shape_text(other)
        ))),
    }
}

/// `obj` read in place as rows of `width` ([`rows`]): `(view, row count, single)`.
pub fn table<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    width: usize,
    name: &str,
) -> PyResult<(View<'py>, usize, bool)> {
    let view = view(py, obj, name)?;
    let (n, single) = rows(&view.shape, width, name)?;
    Ok((view, n, single))
}

/// A (3,) position (m) from `obj`, or a `ValueError` naming `name`.
pub fn point(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let floats = floats(py, obj, name)?;
    match floats.values.as_slice() {
        [x, y, z] if floats.shape.len() == 1 => Ok([*x, *y, *z]),
        _ => Err(PyValueError::new_err(format!(
            "{name} must have shape (3,), got {}",
            shape_text(&floats.shape)
        ))),
    }
}

/// A 1-D float64 array owning `values`.
pub fn array1<'py>(py: Python<'py>, values: Vec<f64>) -> Bound<'py, PyAny> {
    Array1::from_vec(values).into_pyarray(py).into_any()
}

/// A 1-D array of any element NumPy knows.
pub fn array1_of<'py, T: numpy::Element>(py: Python<'py>, values: Vec<T>) -> Bound<'py, PyAny> {
    Array1::from_vec(values).into_pyarray(py).into_any()
}

/// A `(rows, width)` float64 array owning `values` (C order); `values` holds `rows * width`.
pub fn array2<'py>(py: Python<'py>, values: Vec<f64>, width: usize) -> PyResult<Bound<'py, PyAny>> {
    let rows = values.len().checked_div(width).unwrap_or(0);
    Array2::from_shape_vec((rows, width), values)
        .map(|a| a.into_pyarray(py).into_any())
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))
}

/// A `(a, b, c)` float64 array owning `values` (C order).
pub fn array3<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    shape: (usize, usize, usize),
) -> PyResult<Bound<'py, PyAny>> {
    Array3::from_shape_vec(shape, values)
        .map(|a| a.into_pyarray(py).into_any())
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))
}

/// A library error as a Python exception: [`RobotFileError`] (a `ValueError`) with `line`,
/// `column` and `key` for a robot file, a `ValueError` with the library's message otherwise.
/// `text` is the robot file's text, from which the key at the line is read.
pub fn robot_file_error(py: Python<'_>, error: &dscr::Error, text: &str) -> PyErr {
    let dscr::Error::RobotFile {
        line,
        column,
        source,
    } = error
    else {
        return value_error(error);
    };
    let message = format!("line {line}, column {column}: {source}");
    let key = match source.as_ref() {
        dscr::RobotFileError::CoordinateCount { key, .. } => Some(key.clone()),
        _ => key_at_line(text, *line),
    };
    let err = RobotFileError::new_err(message);
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail in practice; if it did,
    // the exception would still carry its message.
    let _ = value.setattr("line", *line);
    let _ = value.setattr("column", *column);
    let _ = value.setattr("key", key);
    err
}

/// The key assigned on line `line` (from 1) of `text`, or the table a `[header]` line opens.
fn key_at_line(text: &str, line: usize) -> Option<String> {
    let source = text.lines().nth(line.checked_sub(1)?)?.trim();
    if let Some((key, _)) = source.split_once('=') {
        return Some(key.trim().to_owned()).filter(|k| !k.is_empty());
    }
    source
        .strip_prefix('[')
        .map(|rest| {
            rest.trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_owned()
        })
        .filter(|k| !k.is_empty())
}

/// A library error as a `ValueError` with its message.
pub fn value_error(error: &dscr::Error) -> PyErr {
    PyValueError::new_err(error.to_string())
}

/// `value`, or a `ValueError` naming `name` when it is not finite.
pub fn finite(value: f64, name: &str) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be finite (got {value})"
        )))
    }
}
