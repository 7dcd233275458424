//! Plain-data conversions through JSON: Python dicts <-> the crates' serde types.
//!
//! The serde names are the documented Python names (`{"kind": "sine", ...}`), so going through
//! `json` keeps one definition of every field instead of a hand-written converter per type.

use pyo3::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::errors::{SrnpbError, parameter_error};

/// A serde value as the Python object `json.loads` makes of it (dicts, lists, floats, str).
pub fn to_python<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| SrnpbError::new_err(format!("internal: cannot serialise: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A JSON value of a Python object (dicts, lists, numbers, strings).
pub fn value(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<serde_json::Value> {
    let text: String = obj
        .py()
        .import("json")?
        .call_method1("dumps", (obj,))
        .and_then(|s| s.extract())
        .map_err(|e| {
            parameter_error(format!(
                "{what}: not plain data (dict, list, number, str): {e}"
            ))
        })?;
    serde_json::from_str(&text).map_err(|e| parameter_error(format!("{what}: {e}")))
}

/// A serde type from a JSON value, with the field problem named.
pub fn from_value<T: DeserializeOwned>(v: serde_json::Value, what: &str) -> PyResult<T> {
    serde_json::from_value(v).map_err(|e| parameter_error(format!("{what}: {e}")))
}
