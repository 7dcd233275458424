//! Model files: versioned serde JSON with explicit weight shapes, written atomically.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::atomic::write_atomic;
use crate::config::Config;
use crate::encoding::{Codec, Scaler};
use crate::error::{Error, Result};
use crate::input::{InputKind, read_text};
use crate::model::{Model, TrainingMeta, check_sample_period, check_unit};
use crate::network::{Net, Shape};
use crate::shape::ShapeNet;

/// Value of the `format` field that marks a srnpb model file.
pub const MODEL_FORMAT: &str = "srnpb-model";
/// Format version this library writes and reads.
pub const MODEL_VERSION: u32 = 2;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Matrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Weights {
    /// hidden × [input | context | pb].
    w: Matrix,
    b_h: Vec<f64>,
    /// [output | rnnpb context] × hidden.
    v: Matrix,
    b_o: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Pattern {
    label: String,
    /// PB internal values, the state training left.
    u: Vec<f64>,
    /// PB outputs squash(u), for readers of the file; recomputed on load.
    p: Vec<f64>,
    /// The first rows of the label's first training sequence relative to its first row
    /// (metres, row-major): how the pattern sets off.
    start: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    format: String,
    version: u32,
    config: Config,
    dim: usize,
    scaler: Scaler,
    weights: Weights,
    patterns: Vec<Pattern>,
    meta: TrainingMeta,
    /// The shape network of classification; absent in files of models without one (fewer
    /// than two labels, or written before it existed: those load, and refuse to classify).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shape: Option<ShapeNet>,
}

fn bad(msg: impl Into<String>) -> Error {
    Error::ModelFormat(msg.into())
}

impl ModelFile {
    fn from_model(m: &Model) -> ModelFile {
        let s = m.net.shape;
        let p = m.net.params();
        ModelFile {
            format: MODEL_FORMAT.into(),
            version: MODEL_VERSION,
            config: m.config.clone(),
            dim: m.codec.dim,
            scaler: m.codec.scaler.clone(),
            weights: Weights {
                w: Matrix {
                    rows: s.n_h,
                    cols: s.n_zf(),
                    data: p[..s.bh_off()].to_vec(),
                },
                b_h: p[s.bh_off()..s.v_off()].to_vec(),
                v: Matrix {
                    rows: s.n_ot(),
                    cols: s.n_h,
                    data: p[s.v_off()..s.bo_off()].to_vec(),
                },
                b_o: p[s.bo_off()..].to_vec(),
            },
            patterns: m
                .labels
                .iter()
                .zip(&m.pb_u)
                .zip(&m.pb_p)
                .zip(&m.start_rows)
                .map(|(((label, u), p), start)| Pattern {
                    label: label.clone(),
                    u: u.clone(),
                    p: p.clone(),
                    start: start.clone(),
                })
                .collect(),
            meta: m.meta.clone(),
            shape: m.shape.as_deref().cloned(),
        }
    }

    fn into_model(self) -> Result<Model> {
        self.config
            .validate()
            .map_err(|e| bad(format!("config: {e}")))?;
        if self.dim == 0 || self.dim > 4096 {
            return Err(bad(format!("dim {} out of range", self.dim)));
        }
        let shape = Shape::new(&self.config, self.dim);
        let w = &self.weights;
        let expect = |what: &str, got: (usize, usize, usize), rows: usize, cols: usize| {
            if got != (rows, cols, rows * cols) {
                return Err(bad(format!(
                    "{what} is {}x{} with {} values, expected {rows}x{cols}",
                    got.0, got.1, got.2
                )));
            }
            Ok(())
        };
        expect(
            "weights.w",
            (w.w.rows, w.w.cols, w.w.data.len()),
            shape.n_h,
            shape.n_zf(),
        )?;
        expect(
            "weights.v",
            (w.v.rows, w.v.cols, w.v.data.len()),
            shape.n_ot(),
            shape.n_h,
        )?;
        expect("weights.b_h", (w.b_h.len(), 1, w.b_h.len()), shape.n_h, 1)?;
        expect(
            "weights.b_o",
            (w.b_o.len(), 1, w.b_o.len()),
            shape.n_ot(),
            1,
        )?;
        let mut params = Vec::with_capacity(shape.n_params());
        for part in [&w.w.data, &w.b_h, &w.v.data, &w.b_o] {
            params.extend_from_slice(part);
        }
        if params.iter().any(|v| !v.is_finite()) {
            return Err(bad("weights hold a non-finite value"));
        }
        self.scaler.validate(self.dim)?;
        check_sample_period(self.meta.sample_period).map_err(|e| bad(format!("meta: {e}")))?;
        check_unit(self.meta.unit.as_deref()).map_err(|e| bad(format!("meta: {e}")))?;
        if self.patterns.is_empty() {
            return Err(bad("no trained patterns"));
        }
        let mut labels = Vec::with_capacity(self.patterns.len());
        let mut pb_u = Vec::with_capacity(self.patterns.len());
        let mut start_rows = Vec::with_capacity(self.patterns.len());
        for pat in self.patterns {
            if pat.label.is_empty() || labels.contains(&pat.label) {
                return Err(bad(format!(
                    "pattern label {:?} is empty or repeated",
                    pat.label
                )));
            }
            if pat.u.len() != shape.n_pb || pat.u.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "PB of {:?} must be {} finite values",
                    pat.label, shape.n_pb
                )));
            }
            let rows_ok = !pat.start.is_empty() && pat.start.len().is_multiple_of(self.dim);
            if !rows_ok || pat.start.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "start of {:?} must be rows of {} finite values",
                    pat.label, self.dim
                )));
            }
            labels.push(pat.label);
            pb_u.push(pat.u);
            start_rows.push(pat.start);
        }
        if let Some(sh) = &self.shape {
            sh.validate(&labels)
                .map_err(|e| bad(format!("shape: {e}")))?;
        }
        let codec = Codec::new(&self.config, self.dim, self.scaler);
        let net = Net::from_params(shape, params);
        let mut model =
            Model::from_parts(self.config, net, codec, labels, pb_u, start_rows, self.meta);
        model.shape = self.shape.map(Box::new);
        Ok(model)
    }
}

impl Serialize for Model {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        ModelFile::from_model(self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Model {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Model, D::Error> {
        let file = ModelFile::deserialize(deserializer)?;
        if file.format != MODEL_FORMAT {
            return Err(serde::de::Error::custom(format!(
                "format {:?} is not {MODEL_FORMAT:?}",
                file.format
            )));
        }
        if file.version != MODEL_VERSION {
            return Err(serde::de::Error::custom(Error::ModelVersion {
                found: file.version,
                expected: MODEL_VERSION,
            }));
        }
        file.into_model().map_err(serde::de::Error::custom)
    }
}

impl Model {
    /// The model as versioned JSON.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(&ModelFile::from_model(self)).map_err(|e| bad(e.to_string()))
    }

    /// A model from JSON written by [`Model::to_json`]; refuses foreign, broken or other-version files.
    pub fn from_json(s: &str) -> Result<Model> {
        let value: serde_json::Value =
            serde_json::from_str(s).map_err(|e| bad(format!("invalid JSON: {e}")))?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(MODEL_FORMAT) => {}
            other => {
                return Err(bad(format!(
                    "format field is {other:?}, expected {MODEL_FORMAT:?}"
                )));
            }
        }
        let version = value
            .get("version")
            .and_then(|v| v.as_u64())
            .ok_or_else(|| bad("no numeric version field"))?;
        if version != u64::from(MODEL_VERSION) {
            return Err(Error::ModelVersion {
                found: u32::try_from(version).unwrap_or(u32::MAX),
                expected: MODEL_VERSION,
            });
        }
        // Parse the text again rather than the Value so floats keep their exact round trip.
        let file: ModelFile = serde_json::from_str(s).map_err(|e| bad(e.to_string()))?;
        file.into_model()
    }

    /// Writes the model to `path` with [`crate::Output`]: atomically for a regular file (a crash
    /// never leaves a half-written model), streamed for `-` (stdout), devices and FIFOs.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let json = self.to_json()?;
        write_atomic(path, json.as_bytes())
    }

    /// Reads a model written by [`Model::save`] (`-`: standard input), refusing files over
    /// [`crate::MAX_MODEL_MB`] (or `SRNPB_MAX_MODEL_MB`).
    pub fn load(path: impl AsRef<Path>) -> Result<Model> {
        let path = path.as_ref();
        let text = read_text(path, InputKind::Model)?;
        Model::from_json(&text)
    }
}
