//! Validated trajectories: rows of positions in metres.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, check_finite_rows};

/// A sequence of positions (T rows of `dim` values, metres), row-major, all finite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawSequence")]
pub struct Sequence {
    dim: usize,
    data: Vec<f64>,
}

/// The unchecked serde shape, so deserialised sequences are validated like constructed ones.
#[derive(Deserialize)]
struct RawSequence {
    dim: usize,
    data: Vec<f64>,
}

impl TryFrom<RawSequence> for Sequence {
    type Error = Error;
    fn try_from(raw: RawSequence) -> Result<Self> {
        Sequence::new(raw.dim, raw.data)
    }
}

impl Sequence {
    /// A sequence from row-major data; `dim > 0`, `data.len() % dim == 0`, all values finite.
    pub fn new(dim: usize, data: Vec<f64>) -> Result<Self> {
        if dim == 0 {
            return Err(Error::param(
                "dim",
                dim,
                "a sequence needs at least one coordinate",
            ));
        }
        if !data.len().is_multiple_of(dim) {
            return Err(Error::WidthMismatch {
                what: format!(
                    "sequence data of {} values is not a whole number of rows",
                    data.len()
                ),
                expected: dim,
                got: data.len() % dim,
            });
        }
        check_finite_rows("sequence", &data, dim)?;
        Ok(Sequence { dim, data })
    }

    /// A two-dimensional sequence from (x, y) rows.
    pub fn from_xy(rows: &[[f64; 2]]) -> Result<Self> {
        Sequence::new(2, rows.iter().flatten().copied().collect())
    }

    /// Number of rows (time steps).
    pub fn len(&self) -> usize {
        self.data.len() / self.dim
    }

    /// Whether the sequence has no rows.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Values per row.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Row `t`; panics if `t >= len()` like slice indexing.
    pub fn row(&self, t: usize) -> &[f64] {
        &self.data[t * self.dim..(t + 1) * self.dim]
    }

    /// All values, row-major.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// The row-major values, consuming the sequence.
    pub fn into_vec(self) -> Vec<f64> {
        self.data
    }

    /// Constructor for data the crate produced itself and knows to be well-formed.
    pub(crate) fn from_parts(dim: usize, data: Vec<f64>) -> Sequence {
        debug_assert!(dim > 0 && data.len().is_multiple_of(dim));
        Sequence { dim, data }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates_shape_and_values() {
        let s = Sequence::from_xy(&[[0.0, 1.0], [2.0, 3.0]]).unwrap();
        assert_eq!((s.len(), s.dim(), s.row(1)), (2, 2, &[2.0, 3.0][..]));
        assert!(matches!(
            Sequence::new(0, vec![]),
            Err(Error::InvalidParameter { name: "dim", .. })
        ));
        assert!(matches!(
            Sequence::new(2, vec![1.0; 3]),
            Err(Error::WidthMismatch { got: 1, .. })
        ));
        assert!(matches!(
            Sequence::new(2, vec![1.0, f64::NAN]),
            Err(Error::NonFinite { index: 1, .. })
        ));
        assert!(Sequence::new(3, vec![]).unwrap().is_empty());
    }

    #[test]
    fn deserialising_validates() {
        let ok: Sequence = serde_json::from_str(r#"{"dim":1,"data":[1.0,2.0]}"#).unwrap();
        assert_eq!(ok.len(), 2);
        assert!(serde_json::from_str::<Sequence>(r#"{"dim":2,"data":[1.0]}"#).is_err());
    }
}
