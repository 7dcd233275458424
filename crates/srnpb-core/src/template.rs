//! A recogniser without a network, as constant velocity is a predictor without one: the label of
//! the training window nearest to the last `l` observations, in the model's own encoding.

use crate::encoding::{Codec, CodecState};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::sequence::Sequence;

/// How the observed window is compared with each training window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TemplateMetric {
    /// Sum of squared differences, row by row.
    Euclidean,
    /// Dynamic time warping with squared row differences, rows at most `band` apart matched.
    Dtw {
        /// Sakoe-Chiba band half-width (rows).
        band: usize,
    },
}

/// Nearest-window template matching over a sliding window, the baseline for [`crate::Recogniser`].
///
/// Every window of every training recording is a template (the recordings are encoded once, the
/// windows are views into them); each observation costs O(templates · l) and allocates nothing.
/// Until `l` observations are in, the last `n` observed rows are matched against the last `n`
/// rows of each template.
#[derive(Clone, Debug)]
pub struct TemplateRecogniser {
    codec: Codec,
    window: usize,
    metric: TemplateMetric,
    /// Every training recording encoded, one after another, row-major.
    data: Vec<f64>,
    /// First row in `data`, rows and label index of each recording.
    recordings: Vec<(usize, usize, usize)>,
    st: CodecState,
    /// The last `window` encoded observations, oldest first.
    query: Vec<f64>,
    rows: usize,
    label: usize,
    distance: f64,
    prev: Vec<f64>,
    cur: Vec<f64>,
}

impl TemplateRecogniser {
    /// Templates from `data` (label, recording), labelled with `model`'s labels and encoded with
    /// its encoding; `window` defaults to the model's recognition window.
    ///
    /// ```
    /// use srnpb_core::*;
    /// let walk = |f: f64| -> Sequence {
    ///     let rows: Vec<[f64; 2]> = (0..80).map(|t| [0.01 * t as f64, 0.03 * (f * t as f64).sin()]).collect();
    ///     Sequence::from_xy(&rows).unwrap()
    /// };
    /// let data = vec![("slow".to_string(), walk(0.1)), ("fast".to_string(), walk(0.4))];
    /// let model = train(&data, &Config { epochs: 5, ..Config::default() }).unwrap();
    /// let mut base = TemplateRecogniser::new(&model, &data, None, TemplateMetric::Euclidean).unwrap();
    /// let labels = base.recognise(&walk(0.4)).unwrap();
    /// assert_eq!(model.labels()[labels[79]], "fast");
    /// ```
    pub fn new(
        model: &Model,
        data: &[(String, Sequence)],
        window: Option<usize>,
        metric: TemplateMetric,
    ) -> Result<TemplateRecogniser> {
        let window = window.unwrap_or(model.time.config.window);
        if window == 0 {
            return Err(Error::param(
                "window",
                0,
                "the template window must be at least 1 step",
            ));
        }
        if let TemplateMetric::Dtw { band } = metric
            && band >= window
        {
            return Err(Error::param(
                "band",
                band,
                "the DTW band must be shorter than the window",
            ));
        }
        let dim = model.dim();
        let mut all = Vec::new();
        let mut recordings = Vec::with_capacity(data.len());
        for (label, seq) in data {
            model.time.check_seq(seq, label)?;
            let k = model.time.label_index(label)?;
            recordings.push((all.len() / dim, seq.len(), k));
            all.extend(model.time.codec.encode_all(seq.as_slice()));
        }
        if !recordings.iter().any(|r| r.1 >= window) {
            return Err(Error::param(
                "window",
                window,
                "no template recording is as long as the window",
            ));
        }
        Ok(TemplateRecogniser {
            codec: model.time.codec.clone(),
            window,
            metric,
            data: all,
            recordings,
            st: model.time.codec.state(),
            query: vec![0.0; window * dim],
            rows: 0,
            label: 0,
            distance: f64::INFINITY,
            prev: vec![0.0; window + 1],
            cur: vec![0.0; window + 1],
        })
    }

    /// Feeds one observed position (metres) and matches the window ending at it.
    pub fn observe(&mut self, obs: &[f64]) -> Result<()> {
        let dim = self.codec.dim;
        self.codec.check_observation(&self.st, obs)?;
        if self.rows == self.window {
            self.query.copy_within(dim.., 0);
            self.rows -= 1;
        }
        let r = self.rows;
        self.codec
            .encode(&mut self.st, obs, &mut self.query[r * dim..(r + 1) * dim]);
        self.rows += 1;
        self.nearest();
        Ok(())
    }

    /// Finds the nearest template to the current query (the last `rows` observations).
    fn nearest(&mut self) {
        let (dim, n) = (self.codec.dim, self.rows);
        let q = &self.query[..n * dim];
        let (mut best, mut label) = (f64::INFINITY, self.label);
        for &(start, len, k) in &self.recordings {
            if len < n {
                continue;
            }
            for end in n..=len {
                let t = &self.data[(start + end - n) * dim..(start + end) * dim];
                let d = match self.metric {
                    TemplateMetric::Euclidean => euclidean(q, t, best),
                    TemplateMetric::Dtw { band } => {
                        dtw(q, t, dim, band, best, &mut self.prev, &mut self.cur)
                    }
                };
                if d < best {
                    best = d;
                    label = k;
                }
            }
        }
        self.label = label;
        self.distance = best.sqrt();
    }

    /// Label index (into the model's labels) of the nearest template; 0 before any observation.
    pub fn label(&self) -> usize {
        self.label
    }

    /// Distance to the nearest template (root of the summed squared differences, network units).
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// Forgets every observation.
    pub fn reset(&mut self) {
        self.st = self.codec.state();
        self.rows = 0;
        self.label = 0;
        self.distance = f64::INFINITY;
    }

    /// The label index after each row of `seq`, from a fresh start.
    pub fn recognise(&mut self, seq: &Sequence) -> Result<Vec<usize>> {
        self.reset();
        let mut labels = Vec::with_capacity(seq.len());
        for t in 0..seq.len() {
            self.observe(seq.row(t))?;
            labels.push(self.label);
        }
        Ok(labels)
    }
}

/// Squared Euclidean distance of two windows; stops early (returning a value >= `bound`) once
/// the sum passes `bound`. The newest rows, at the end, differ most, so they are summed first.
fn euclidean(q: &[f64], t: &[f64], bound: f64) -> f64 {
    let mut s = 0.0;
    for (a, b) in q.rchunks(8).zip(t.rchunks(8)) {
        s += a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
        if s >= bound {
            return s;
        }
    }
    s
}

/// Banded DTW of two windows of equal length (rows of `dim`), squared row differences summed
/// along the cheapest path; stops early (returning infinity) once every cell of a row passes
/// `bound`. `prev` and `cur` hold at least rows + 1 values.
fn dtw(
    q: &[f64],
    t: &[f64],
    dim: usize,
    band: usize,
    bound: f64,
    prev: &mut [f64],
    cur: &mut [f64],
) -> f64 {
    let (mut prev, mut cur) = (prev, cur);
    let n = q.len() / dim;
    let cost = |i: usize, j: usize| {
        q[i * dim..(i + 1) * dim]
            .iter()
            .zip(&t[j * dim..(j + 1) * dim])
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
    };
    prev[..=n].fill(f64::INFINITY);
    prev[0] = 0.0;
    for i in 0..n {
        cur[..=n].fill(f64::INFINITY);
        let (lo, hi) = (i.saturating_sub(band), (i + band).min(n - 1));
        let mut row_min = f64::INFINITY;
        for j in lo..=hi {
            let m = prev[j].min(prev[j + 1]).min(cur[j]);
            let v = cost(i, j) + m;
            cur[j + 1] = v;
            row_min = row_min.min(v);
        }
        if row_min >= bound {
            return f64::INFINITY;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dtw_without_band_is_euclidean_and_warps_within_it() {
        let q = [0.0, 1.0, 2.0, 3.0, 3.0, 3.0];
        let t = [0.0, 0.0, 1.0, 2.0, 3.0, 3.0];
        let (mut p, mut c) = (vec![0.0; 7], vec![0.0; 7]);
        let e = euclidean(&q, &t, f64::INFINITY);
        assert_eq!(e, 3.0);
        assert_eq!(dtw(&q, &t, 1, 0, f64::INFINITY, &mut p, &mut c), e);
        // One row of shift is undone by a band of one.
        assert_eq!(dtw(&q, &t, 1, 1, f64::INFINITY, &mut p, &mut c), 0.0);
        assert_eq!(dtw(&q, &t, 1, 0, 1.0, &mut p, &mut c), f64::INFINITY);
        assert!(euclidean(&q, &t, 1.0) >= 1.0);
    }
}
