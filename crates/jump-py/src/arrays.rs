//! Reading numpy arrays into Rust buffers with shape and finiteness checks, and building the
//! result arrays without copying.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::{Bound, Python};

use crate::errors::{Error, Result};

/// A flat row-major copy of `array` and its shape.
pub(crate) fn to_vec(array: &PyReadonlyArrayDyn<'_, f64>) -> (Vec<f64>, Vec<usize>) {
    let shape = array.shape().to_vec();
    let data = match array.as_slice() {
        Ok(s) => s.to_vec(),
        // Not C-contiguous (a slice with steps, a transpose): copy in logical order.
        Err(_) => array.as_array().iter().copied().collect(),
    };
    (data, shape)
}

/// Fails with [`Error::NonFinite`] at the first NaN or infinity.
pub(crate) fn check_finite(what: &'static str, data: &[f64]) -> Result<()> {
    match data.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(Error::NonFinite {
            what,
            index,
            value: data[index],
        }),
    }
}

/// `array` as a vector of exactly `len` values (shape `(len,)`).
pub(crate) fn vector(
    what: &'static str,
    array: &PyReadonlyArrayDyn<'_, f64>,
    len: usize,
) -> Result<Vec<f64>> {
    let (data, shape) = to_vec(array);
    if shape != [len] {
        return Err(Error::Shape {
            what,
            expected: format!("({len},)"),
            got: shape,
        });
    }
    Ok(data)
}

/// `array` as `rows` rows of `cols` values (shape `(rows, cols)`), flattened row-major.
pub(crate) fn matrix(
    what: &'static str,
    array: &PyReadonlyArrayDyn<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<Vec<f64>> {
    let (data, shape) = to_vec(array);
    if shape != [rows, cols] {
        return Err(Error::Shape {
            what,
            expected: format!("({rows}, {cols})"),
            got: shape,
        });
    }
    Ok(data)
}

/// A 1-D numpy array owning `data` (no copy).
pub(crate) fn array1<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
) -> Bound<'py, PyArray1<T>> {
    data.into_pyarray(py)
}

/// A 2-D numpy array of `rows` rows owning `data` (no copy). `data.len()` must be a multiple of
/// `rows`.
pub(crate) fn array2<'py, T: numpy::Element>(
    py: Python<'py>,
    rows: usize,
    data: Vec<T>,
) -> Result<Bound<'py, PyArray2<T>>> {
    let cols = data.len().checked_div(rows).unwrap_or(0);
    let len = data.len();
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|_| Error::Shape {
            what: "result",
            expected: format!("{rows} rows"),
            got: vec![len],
        })
}
