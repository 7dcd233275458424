//! Conversions between numpy array-likes and the core's row-major sequences.
//!
//! Inputs go through numpy's own coercion (lists, int arrays, strided views all work), float64
//! arrays and tuples or lists of floats through a shortcut that gives the same values; every
//! failure becomes a `DataError` that names the argument, so no input reaches the core unchecked.

use numpy::ndarray::{Array1, Array2, ArrayViewD};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyFloat, PyList, PyTuple, PyType};
use srnpb_core::Sequence;

use crate::errors::{SrnpbError, data_error};

/// Loads numpy and its C API now, at import: loaded lazily, the first array made after a long
/// call would meet a pending KeyboardInterrupt inside numpy's import and panic. Without numpy
/// the import of srnpb fails with an ImportError saying so.
pub fn import_numpy(py: Python<'_>) -> PyResult<()> {
    py.import("numpy").map_err(|e| {
        pyo3::exceptions::PyImportError::new_err(format!(
            "srnpb needs numpy, which cannot be imported: {e}"
        ))
    })?;
    // Touching an array type initialises numpy's C-API table (PY_ARRAY_API).
    let _ = PyArray1::<f64>::zeros(py, 0, false);
    ASARRAY.import(py, "numpy", "asarray")?;
    FLOAT64.import(py, "numpy", "float64")?;
    Ok(())
}

/// `numpy.asarray` and `numpy.float64`, looked up at import.
static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
static FLOAT64: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// Reads `obj` as a float64 array of any shape: (shape, row-major values). Only real numbers
/// pass (numpy dtype kinds int, unsigned, float): bool, complex, string and object arrays are
/// refused rather than cast (True as 1, a complex number without its imaginary part).
fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    // The common inputs skip numpy's coercion, which costs more than a streaming step's
    // conversion should: a float64 array is read as it is, a tuple or list of floats
    // (`push((x, y))`) item by item; both give the values `asarray` would.
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        // numpy hands over unaligned float64 too (a view at an odd byte offset of a buffer);
        // a view over them would read them as aligned, so numpy copies them first.
        if !aligned(array) {
            return floats(&array.call_method0("copy")?, what);
        }
        // A C-ordered one is copied as it lies, without a borrow or a view.
        if array.is_c_contiguous()
            && let Ok(values) = array.to_vec()
        {
            return Ok((array.shape().to_vec(), values));
        }
        if let Ok(array) = array.try_readonly() {
            return Ok(values(array.as_array()));
        }
    }
    if let Some(values) = float_items(obj)? {
        return Ok((vec![values.len()], values));
    }
    let py = obj.py();
    let array = ASARRAY
        .import(py, "numpy", "asarray")?
        .call1((obj,))
        .map_err(|e| data_error(format!("{what}: expected an array of numbers ({e})")))?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u" | "f") {
        return Err(data_error(format!(
            "{what}: expected real numbers, got an array of dtype {}",
            dtype.str()?
        )));
    }
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> = array
        .extract()
        .map_err(|e| data_error(format!("{what}: expected an array of numbers ({e})")))?;
    if !aligned(&arr) {
        return floats(&array.call_method0("copy")?, what);
    }
    Ok(values(arr.as_array()))
}

/// Whether a view over `array`'s data may read it as f64: numpy's flag, and the pointer itself
/// (an empty array may carry an odd pointer with the flag set).
fn aligned(array: &Bound<'_, PyArrayDyn<f64>>) -> bool {
    array.is_aligned() && (array.data() as usize).is_multiple_of(std::mem::align_of::<f64>())
}

/// The shape and row-major values of a view. `iter` walks in logical C order, so
/// non-contiguous and Fortran-ordered views come out right.
fn values(view: ArrayViewD<'_, f64>) -> (Vec<usize>, Vec<f64>) {
    (view.shape().to_vec(), view.iter().copied().collect())
}

/// The values of a tuple or list whose items are all Python floats or numpy float64 scalars
/// (exactly: a subclass's `__float__` might say otherwise), or None for anything else.
fn float_items(obj: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f64>>> {
    let items = if let Ok(tuple) = obj.cast::<PyTuple>() {
        tuple.as_sequence().clone()
    } else if let Ok(list) = obj.cast::<PyList>() {
        list.as_sequence().clone()
    } else {
        return Ok(None);
    };
    let float64 = FLOAT64.import(obj.py(), "numpy", "float64")?;
    let mut out = Vec::with_capacity(items.len()?);
    for item in items.try_iter()? {
        let item = item?;
        if !(item.is_exact_instance_of::<PyFloat>() || item.get_type().is(float64)) {
            return Ok(None);
        }
        out.push(item.cast_into::<PyFloat>()?.value());
    }
    Ok(Some(out))
}

/// A (T, dim) array-like as a sequence of positions in metres.
pub fn sequence(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Sequence> {
    let (shape, data) = floats(obj, what)?;
    match shape[..] {
        [_, dim] => named(what, Sequence::new(dim, data)),
        _ => Err(data_error(format!(
            "{what}: expected shape (T, dim), got shape {shape:?}"
        ))),
    }
}

/// A 1-D array-like of length `len` (or any length if `None`).
pub fn vector(obj: &Bound<'_, PyAny>, what: &str, len: Option<usize>) -> PyResult<Vec<f64>> {
    let (shape, data) = floats(obj, what)?;
    match (&shape[..], len) {
        (&[n], Some(want)) if n != want => Err(data_error(format!(
            "{what}: expected {want} values, got {n}"
        ))),
        (&[_], _) => Ok(data),
        _ => Err(data_error(format!(
            "{what}: expected a 1-D array, got shape {shape:?}"
        ))),
    }
}

/// A start position (dim,) or a primer of several rows (k, dim) as a sequence.
pub fn primer(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Sequence> {
    let (shape, data) = floats(obj, what)?;
    let dim = match shape[..] {
        [dim] | [_, dim] => dim,
        _ => {
            return Err(data_error(format!(
                "{what}: expected a position (dim,) or rows (k, dim), got shape {shape:?}"
            )));
        }
    };
    named(what, Sequence::new(dim, data))
}

/// A sequence, or a `DataError` whose message starts with the argument's name.
fn named(what: &str, seq: srnpb_core::Result<Sequence>) -> PyResult<Sequence> {
    seq.map_err(|e| data_error(format!("{what}: {e}")))
}

/// PB outputs given from Python: one vector (n_pb,), or one per course network (k, n_pb).
pub enum Pbs {
    /// One PB vector.
    One(Vec<f64>),
    /// One PB vector per course network.
    Each(Vec<Vec<f64>>),
}

/// PB outputs of `len` values each, as one vector (n,) or a stack of them (k, n).
pub fn pbs(obj: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Pbs> {
    let (shape, data) = floats(obj, what)?;
    match shape[..] {
        [n] | [_, n] if n != len => Err(data_error(format!(
            "{what}: expected {len} values per PB vector, got {n}"
        ))),
        [_] => Ok(Pbs::One(data)),
        [_, n] => Ok(Pbs::Each(data.chunks(n).map(<[f64]>::to_vec).collect())),
        _ => Err(data_error(format!(
            "{what}: expected shape (n_pb,) or (course networks, n_pb), got shape {shape:?}"
        ))),
    }
}

/// An owned (T, dim) float64 array of a sequence (moved, not copied).
pub fn rows(py: Python<'_>, seq: Sequence) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let (t, dim) = (seq.len(), seq.dim());
    matrix(py, t, dim, seq.into_vec())
}

/// An owned (rows, cols) float64 array from row-major values.
pub fn matrix(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let n = data.len();
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|_| {
            SrnpbError::new_err(format!("internal: {n} values do not fill ({rows}, {cols})"))
        })
}

/// An owned 1-D float64 array.
pub fn array1(py: Python<'_>, data: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    Array1::from(data).into_pyarray(py)
}
