//! Model files: versioned serde JSON with explicit weight shapes and a checksum of the contents,
//! written atomically.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::classify::ShapeNet;
use crate::config::Config;
use crate::encoding::{Codec, Scaler};
use crate::error::{Error, MAX_NETWORK_VALUE, Result};
use crate::evidence::Evidence;
use crate::generate::CourseNet;
use crate::io::write_atomic;
use crate::io::{InputKind, read_text};
use crate::model::Model;
use crate::net::{Net, Shape};
use crate::srnpb::{Srnpb, TrainingMeta, check_sample_period, check_unit};

/// Value of the `format` field that marks a srnpb model file.
pub const MODEL_FORMAT: &str = "srnpb-model";
/// Format version this library writes and reads.
pub const MODEL_VERSION: u32 = 3;
/// The previous version, the same fields without `checksum`: still read, unchecked.
pub const MODEL_VERSION_UNSEALED: u32 = 2;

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
    /// The course networks of generation; absent in files of models without them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    course: Option<CourseNet>,
    /// The evidence readout that names the pattern during recognition; absent in files of
    /// models without one (one label, or written before it existed: those name by the PB).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    evidence: Option<Evidence>,
    /// [`checksum`] of every other field (version 3 on; absent in version 2 files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    checksum: Option<String>,
}

/// FNV-1a, 64 bits: enough to catch a damaged or hand-edited file, not a signature.
struct Fnv(u64);

impl Fnv {
    fn feed(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Feeds a JSON value in a canonical form: keys sorted, numbers as serde_json prints them
    /// (shortest round trip), strings length-prefixed. Whitespace and key order do not count.
    fn value(&mut self, v: &serde_json::Value) {
        use serde_json::Value;
        match v {
            Value::Null => self.feed(b"n"),
            Value::Bool(b) => self.feed(if *b { b"t" } else { b"f" }),
            Value::Number(n) => {
                self.feed(b"#");
                self.feed(n.to_string().as_bytes());
                self.feed(b";");
            }
            Value::String(s) => self.string(s),
            Value::Array(items) => {
                self.feed(b"[");
                items.iter().for_each(|item| self.value(item));
                self.feed(b"]");
            }
            Value::Object(map) => {
                let mut keys: Vec<&String> = map.keys().collect();
                keys.sort();
                self.feed(b"{");
                for k in keys {
                    self.string(k);
                    self.value(&map[k]);
                }
                self.feed(b"}");
            }
        }
    }

    fn string(&mut self, s: &str) {
        self.feed(format!("\"{}:", s.len()).as_bytes());
        self.feed(s.as_bytes());
    }
}

/// The checksum a model file's JSON (without its `checksum` field) must carry.
fn checksum(value: &serde_json::Value) -> String {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    h.value(value);
    format!("fnv1a64:{:016x}", h.0)
}

/// Takes the `checksum` field out of a file's JSON and refuses the file unless it matches the
/// rest; version 2 files have none and pass unchecked.
fn verify(value: &mut serde_json::Value, version: u32) -> Result<()> {
    let stored = value.as_object_mut().and_then(|o| o.remove("checksum"));
    if version == MODEL_VERSION_UNSEALED {
        return match stored {
            None => Ok(()),
            Some(_) => Err(bad(
                "version 2 files carry no checksum, yet this one has one: set \"version\": 3, \
                 or remove \"checksum\" to load it unchecked",
            )),
        };
    }
    let Some(serde_json::Value::String(stored)) = stored else {
        return Err(bad(format!(
            "no checksum field (version {MODEL_VERSION} files carry one)"
        )));
    };
    let actual = checksum(value);
    if stored != actual {
        return Err(bad(format!(
            "checksum mismatch: the file was damaged or edited after it was written (stored \
             {stored}, the contents give {actual})"
        )));
    }
    Ok(())
}

/// Refuses versions other than [`MODEL_VERSION`] and [`MODEL_VERSION_UNSEALED`].
fn check_version(found: u32) -> Result<()> {
    if found == MODEL_VERSION || found == MODEL_VERSION_UNSEALED {
        Ok(())
    } else {
        Err(Error::ModelVersion {
            found,
            expected: MODEL_VERSION,
        })
    }
}

fn bad(msg: impl Into<String>) -> Error {
    Error::ModelFormat(msg.into())
}

impl ModelFile {
    /// The file of a model's time network `m` with its shape and course networks, sealed with
    /// its checksum.
    fn sealed(m: &Srnpb, networks: Networks<'_>) -> Result<ModelFile> {
        let mut file = ModelFile::of(m, networks);
        let value = serde_json::to_value(&file).map_err(|e| bad(e.to_string()))?;
        file.checksum = Some(checksum(&value));
        Ok(file)
    }

    /// The sealed file of a model.
    fn of_model(m: &Model) -> Result<ModelFile> {
        ModelFile::sealed(
            &m.time,
            Networks {
                shape: m.shape.as_deref(),
                course: m.course.as_deref(),
                evidence: m.evidence.as_deref(),
            },
        )
    }

    /// A sealed file written by serde.
    fn write<S: serde::Serializer>(
        file: Result<ModelFile>,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        file.map_err(serde::ser::Error::custom)?
            .serialize(serializer)
    }

    /// A file read by serde, refused unless its format, version and checksum are right.
    fn read<'de, D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<ModelFile, D::Error> {
        let file = ModelFile::deserialize(deserializer)?;
        if file.format != MODEL_FORMAT {
            return Err(serde::de::Error::custom(format!(
                "format {:?} is not {MODEL_FORMAT:?}",
                file.format
            )));
        }
        check_version(file.version).map_err(serde::de::Error::custom)?;
        // Other serde formats carry no JSON text: the checksum is checked on the fields as
        // read (a field added later with a default would need a new version here).
        let mut value = serde_json::to_value(&file).map_err(serde::de::Error::custom)?;
        verify(&mut value, file.version).map_err(serde::de::Error::custom)?;
        Ok(file)
    }

    fn of(m: &Srnpb, networks: Networks<'_>) -> ModelFile {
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
            shape: networks.shape.cloned(),
            course: networks.course.cloned(),
            evidence: networks.evidence.cloned(),
            checksum: None,
        }
    }

    fn into_model(self) -> Result<Model> {
        let unchecked = self.version == MODEL_VERSION_UNSEALED;
        let (time, shape, course, evidence) = self.into_parts()?;
        Ok(Model {
            time,
            shape: shape.map(Box::new),
            course: course.map(Box::new),
            evidence: evidence.map(Box::new),
            unchecked,
        })
    }

    /// The file's time network, and its shape and course networks and evidence readout checked
    /// against it.
    fn into_parts(self) -> Result<Parts> {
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
        // Past this bound a step's sums overflow to infinities and NaN, silently wrong results.
        if let Some(v) = params
            .iter()
            .find(|v| !v.is_finite() || v.abs() > MAX_NETWORK_VALUE)
        {
            return Err(bad(format!(
                "weights hold {v:e}; a network's weights are finite and within \
                 ±{MAX_NETWORK_VALUE:e} (was the file edited?)"
            )));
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
        if let Some(course) = &self.course {
            course
                .validate(&labels, self.dim)
                .map_err(|e| bad(format!("course: {e}")))?;
        }
        if let Some(evidence) = &self.evidence {
            evidence
                .validate(labels.len())
                .map_err(|e| bad(format!("evidence: {e}")))?;
        }
        let codec = Codec::new(&self.config, self.dim, self.scaler);
        let net = Net::from_params(shape, params);
        let time = Srnpb::from_parts(self.config, net, codec, labels, pb_u, start_rows, self.meta);
        Ok((time, self.shape, self.course, self.evidence))
    }
}

/// What a model holds beside its time network, as a file writes it.
#[derive(Clone, Copy, Default)]
struct Networks<'a> {
    shape: Option<&'a ShapeNet>,
    course: Option<&'a CourseNet>,
    evidence: Option<&'a Evidence>,
}

/// A file's time network and what it holds beside it.
type Parts = (Srnpb, Option<ShapeNet>, Option<CourseNet>, Option<Evidence>);

impl Serialize for Model {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        ModelFile::write(ModelFile::of_model(self), serializer)
    }
}

impl<'de> Deserialize<'de> for Model {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Model, D::Error> {
        ModelFile::read(deserializer)?
            .into_model()
            .map_err(serde::de::Error::custom)
    }
}

/// A shape or course network is written as a model file of its own, without networks inside.
impl Serialize for Srnpb {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        ModelFile::write(ModelFile::sealed(self, Networks::default()), serializer)
    }
}

impl<'de> Deserialize<'de> for Srnpb {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Srnpb, D::Error> {
        let (net, shape, course, evidence) = ModelFile::read(deserializer)?
            .into_parts()
            .map_err(serde::de::Error::custom)?;
        if shape.is_some() || course.is_some() || evidence.is_some() {
            return Err(serde::de::Error::custom(
                "a shape or course network holds no shape or course networks or evidence \
                 readout of its own",
            ));
        }
        Ok(net)
    }
}

impl Model {
    /// The model as versioned JSON, sealed with a checksum of its contents.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(&ModelFile::of_model(self)?).map_err(|e| bad(e.to_string()))
    }

    /// A model from JSON written by [`Model::to_json`]; refuses foreign, broken, other-version
    /// and damaged files (a checksum that does not match the contents). Version 2 files, from
    /// before the checksum, load unchecked ([`Model::unchecked`]); saving them again writes version 3.
    pub fn from_json(s: &str) -> Result<Model> {
        let mut value: serde_json::Value =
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
        let version = u32::try_from(version).unwrap_or(u32::MAX);
        check_version(version)?;
        verify(&mut value, version)?;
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
