//! `simulate`, `simulate_walk`, `presets` and the `Trajectory` class: the rapier walker.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyString;
use srnpb_core::Cancel;
use srnpb_sim::{CsvOptions, PathSpec, Trajectory as SimTrajectory, WalkerOptions};

use crate::args::{Real, Seed, real};
use crate::arrays::{array1, matrix};
use crate::cancel::detached;
use crate::errors::ToPy;
use crate::json;
use crate::resample::unit;

/// A walk: a preset name or a path spec.
enum Walk {
    Preset(String),
    Path(PathSpec),
}

impl Walk {
    fn from_py(obj: &Bound<'_, PyAny>) -> PyResult<Walk> {
        if let Ok(name) = obj.cast::<PyString>() {
            return Ok(Walk::Preset(name.to_cow()?.into_owned()));
        }
        let spec: PathSpec = json::from_value(json::value(obj, "path")?, "path")?;
        spec.check_given().to_py()?;
        Ok(Walk::Path(spec))
    }

    fn simulate(&self, opts: &WalkerOptions, cancel: &Cancel) -> srnpb_sim::Result<SimTrajectory> {
        match self {
            Walk::Preset(name) => {
                let mut traj = srnpb_sim::simulate_with(&PathSpec::preset(name)?, opts, cancel)?;
                traj.meta.preset = Some(name.clone());
                Ok(traj)
            }
            Walk::Path(spec) => srnpb_sim::simulate_with(spec, opts, cancel),
        }
    }
}

/// The walker options: the simulator's defaults, with the given keywords replacing them.
pub(crate) fn walker_options(
    seed: Option<Seed>,
    sway: Option<Real>,
    period: Option<Real>,
    sample: Option<Real>,
    physics_hz: Option<Real>,
    noise: Option<Real>,
) -> WalkerOptions {
    let mut o = WalkerOptions::default();
    o.seed = seed.map_or(o.seed, |s| s.0);
    o.sway = real(sway).unwrap_or(o.sway);
    o.period = real(period).unwrap_or(o.period);
    o.sample = real(sample).unwrap_or(o.sample);
    o.physics_hz = real(physics_hz).unwrap_or(o.physics_hz);
    o.noise = real(noise).unwrap_or(o.noise);
    o
}

fn run(py: Python<'_>, path: &Bound<'_, PyAny>, opts: WalkerOptions) -> PyResult<SimTrajectory> {
    let walk = Walk::from_py(path)?;
    detached(py, |c| walk.simulate(&opts, c))
}

/// Walk `path` with the simulated robot; the torso's ground-plane positions, shape (T, 2), metres.
///
/// `path` is a preset name (see `presets()`) or a path dict (metres, radians), e.g.
/// `{"kind": "sine", "amplitude": 0.5, "wavenumber": 2.094, "length": 1.2}`. The keywords replace
/// the walker's defaults: `seed`, `sway` (m), `period` (s per gait cycle), `sample` (s between
/// rows), `physics_hz`, `noise` (m, Gaussian on the recorded positions). Releases the GIL.
#[pyfunction]
#[pyo3(signature = (path, *, seed=None, sway=None, period=None, sample=None, physics_hz=None, noise=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    seed: Option<Seed>,
    sway: Option<Real>,
    period: Option<Real>,
    sample: Option<Real>,
    physics_hz: Option<Real>,
    noise: Option<Real>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let opts = walker_options(seed, sway, period, sample, physics_hz, noise);
    let traj = run(py, path, opts)?;
    xy(py, &traj)
}

/// Like `simulate`, but the whole record: a `Trajectory` with times, positions, heading, metadata.
#[pyfunction]
#[pyo3(signature = (path, *, seed=None, sway=None, period=None, sample=None, physics_hz=None, noise=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_walk(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    seed: Option<Seed>,
    sway: Option<Real>,
    period: Option<Real>,
    sample: Option<Real>,
    physics_hz: Option<Real>,
    noise: Option<Real>,
) -> PyResult<Trajectory> {
    let opts = walker_options(seed, sway, period, sample, physics_hz, noise);
    Ok(Trajectory(run(py, path, opts)?))
}

/// The preset walk names: the paper's three trained walks and their untrained variants.
#[pyfunction]
pub fn presets() -> Vec<&'static str> {
    srnpb_sim::PRESETS.to_vec()
}

/// The reference polyline of a path (preset name or dict), shape (N, 2), metres, `spacing` apart.
#[pyfunction]
#[pyo3(signature = (path, spacing=Real(0.01)), text_signature = "(path, spacing=0.01)")]
pub fn path_points<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    spacing: Real,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let Real(spacing) = spacing;
    let spec = match Walk::from_py(path)? {
        Walk::Preset(name) => PathSpec::preset(&name).to_py()?,
        Walk::Path(spec) => spec,
    };
    spec.validate().to_py()?;
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(crate::errors::parameter_error(format!(
            "spacing must be a positive number of metres, got {spacing}"
        )));
    }
    let pts = spec.points(spacing);
    let n = pts.len();
    matrix(py, n, 2, pts.into_iter().flatten().collect())
}

fn xy<'py>(py: Python<'py>, traj: &SimTrajectory) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let n = traj.len();
    matrix(py, n, 2, traj.xy().into_iter().flatten().collect())
}

/// A recorded walk: times `t` (s), positions `xy` (T, 2) in metres, `heading` (rad), `meta` (dict).
#[pyclass(module = "srnpb._srnpb", frozen)]
pub struct Trajectory(pub SimTrajectory);

#[pymethods]
impl Trajectory {
    /// Sample times, shape (T,), seconds.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, self.0.t.clone())
    }

    /// Positions on the ground plane, shape (T, 2), metres.
    #[getter]
    fn xy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        xy(py, &self.0)
    }

    /// Torso heading, shape (T,), radians.
    #[getter]
    fn heading<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, self.0.heading.clone())
    }

    /// Where the walk came from: path, preset, walker options, version, source (a dict).
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_python(py, &self.0.meta)
    }

    /// Write a CSV file `t,x,y,heading` with the metadata in `# ` header lines (atomic).
    fn to_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.0.write_csv(&path)).to_py()
    }

    /// The CSV text that `to_csv` writes.
    fn to_csv_string(&self) -> PyResult<String> {
        self.0.to_csv_string().to_py()
    }

    /// Read a CSV file with `x,y` columns (`t`, `heading` optional). `time_unit` ("s" or "ms"):
    /// the time column's unit; default what its name says (`t_ms` milliseconds, else seconds).
    /// Times are read into seconds.
    #[staticmethod]
    #[pyo3(signature = (path, *, time_unit=None))]
    fn read_csv(py: Python<'_>, path: PathBuf, time_unit: Option<&str>) -> PyResult<Trajectory> {
        let opts = csv_options(time_unit)?;
        py.detach(|| SimTrajectory::read_table(&path, &opts))
            .to_py()
            .map(one)
    }

    /// Parse CSV text as `read_csv` does.
    #[staticmethod]
    #[pyo3(signature = (text, *, time_unit=None))]
    fn from_csv_string(text: &str, time_unit: Option<&str>) -> PyResult<Trajectory> {
        SimTrajectory::table_from_str(text, &csv_options(time_unit)?)
            .to_py()
            .map(one)
    }

    fn __len__(&self) -> usize {
        self.0.len()
    }

    /// The positions `xy`, so that `numpy.asarray(trajectory)` and every function taking an
    /// array of positions take a trajectory.
    #[pyo3(signature = (dtype=None, copy=None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<&Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let xy = xy(py, &self.0)?.into_any();
        if copy == Some(false) {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "a Trajectory's positions are built on request: they cannot be had without a copy",
            ));
        }
        match dtype {
            Some(d) if !d.is_none() => xy.call_method1("astype", (d,)),
            _ => Ok(xy),
        }
    }

    fn __repr__(&self) -> String {
        let name = self.0.meta.preset.as_deref().unwrap_or("custom path");
        format!("Trajectory({name}, {} rows)", self.0.len())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let ctor = slf.get_type().getattr("from_csv_string")?;
        Ok((ctor, (slf.get().0.to_csv_string().to_py()?,)))
    }
}

/// How `read_csv` reads one recording: commas, times in `time_unit`.
fn csv_options(time_unit: Option<&str>) -> PyResult<CsvOptions> {
    Ok(CsvOptions {
        time_unit: unit(time_unit)?,
        ..CsvOptions::default()
    })
}

/// The one recording of a file read without an id column.
fn one(mut recordings: Vec<srnpb_sim::Recording>) -> Trajectory {
    Trajectory(recordings.swap_remove(0).trajectory)
}
