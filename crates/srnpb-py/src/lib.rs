//! srnpb-py: the Python extension module `srnpb._srnpb`.
//!
//! Thin by design: argument conversion, GIL release and error mapping; every computation lives in
//! srnpb-core and srnpb-sim.

mod args;
mod arrays;
mod bag;
mod cancel;
mod classification;
mod course;
mod errors;
mod imitate;
mod json;
mod metrics;
mod model;
mod recognition;
mod resample;
mod sim;
mod state;
mod train;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The paper's Table 1 (one-step RMSE, metres): a list of dicts {walk, x, y, trained}.
#[pyfunction]
fn paper_table(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    srnpb_core::paper::PAPER_TABLE1
        .iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("walk", r.walk)?;
            d.set_item("x", r.x)?;
            d.set_item("y", r.y)?;
            d.set_item("trained", r.trained)?;
            Ok(d)
        })
        .collect()
}

/// The trained family of a walk name: "sine2" -> "sine".
#[pyfunction]
fn family(walk: &str) -> &str {
    srnpb_core::paper::family(walk)
}

#[pymodule]
fn _srnpb(m: &Bound<'_, PyModule>) -> PyResult<()> {
    arrays::import_numpy(m.py())?;
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(imitate::imitate, m)?)?;
    m.add_class::<imitate::Imitation>()?;
    m.add_function(wrap_pyfunction!(sim::simulate_walk, m)?)?;
    m.add_function(wrap_pyfunction!(bag::read_bag, m)?)?;
    m.add_function(wrap_pyfunction!(bag::write_bag, m)?)?;
    m.add_function(wrap_pyfunction!(sim::presets, m)?)?;
    m.add_function(wrap_pyfunction!(sim::path_points, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(model::load, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::rmse, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::one_step_rmse, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::copy_last, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::constant_velocity, m)?)?;
    m.add_function(wrap_pyfunction!(resample::resample, m)?)?;
    m.add_function(wrap_pyfunction!(resample::sample_period, m)?)?;
    m.add_function(wrap_pyfunction!(resample::to_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(paper_table, m)?)?;
    m.add_function(wrap_pyfunction!(family, m)?)?;
    m.add_class::<sim::Trajectory>()?;
    m.add_class::<model::Model>()?;
    m.add_class::<recognition::Recognition>()?;
    m.add_class::<classification::Classification>()?;
    m.add_class::<course::CourseFit>()?;
    m.add_class::<recognition::Step>()?;
    m.add_class::<recognition::Recogniser>()?;
    // A helper of the package's own Python (from_frame), not part of `from _srnpb import *`.
    m.index()?.call_method1("remove", ("_to_seconds",))?;
    Ok(())
}
