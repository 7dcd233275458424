//! The numbers the paper printed, for comparison beside our own results.

/// One column of the paper's Table 1: one-step-ahead RMSE in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperRmse {
    /// Walk name as used by the simulator presets.
    pub walk: &'static str,
    /// RMSE of the x coordinate, metres.
    pub x: f64,
    /// RMSE of the y coordinate, metres.
    pub y: f64,
    /// Whether the network was trained on this walk.
    pub trained: bool,
}

/// Table 1 of Zhong, Weber & Wermter (ICANN 2011), in the paper's column order.
pub const PAPER_TABLE1: [PaperRmse; 6] = [
    PaperRmse {
        walk: "sine",
        x: 0.0714,
        y: 0.0829,
        trained: true,
    },
    PaperRmse {
        walk: "line",
        x: 0.0052,
        y: 0.0066,
        trained: true,
    },
    PaperRmse {
        walk: "circle",
        x: 0.0077,
        y: 0.0108,
        trained: true,
    },
    PaperRmse {
        walk: "sine2",
        x: 0.2655,
        y: 0.1884,
        trained: false,
    },
    PaperRmse {
        walk: "line2",
        x: 0.0187,
        y: 0.0094,
        trained: false,
    },
    PaperRmse {
        walk: "circle2",
        x: 0.0427,
        y: 0.0744,
        trained: false,
    },
];

/// The paper's table row for `walk`, if it has one.
pub fn paper_rmse(walk: &str) -> Option<PaperRmse> {
    PAPER_TABLE1.iter().copied().find(|r| r.walk == walk)
}

/// The trained family of a walk name: `sine2` belongs to `sine`, and so on.
///
/// ```
/// assert_eq!(srnpb_core::paper::family("circle2"), "circle");
/// assert_eq!(srnpb_core::paper::family("line13"), "line");
/// ```
pub fn family(walk: &str) -> &str {
    walk.trim_end_matches(|c: char| c.is_ascii_digit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_has_the_printed_values() {
        let sine2 = paper_rmse("sine2").unwrap();
        assert_eq!((sine2.x, sine2.y, sine2.trained), (0.2655, 0.1884, false));
        assert_eq!(PAPER_TABLE1.iter().filter(|r| r.trained).count(), 3);
        assert!(paper_rmse("zigzag").is_none());
        assert_eq!(family("line2"), "line");
        assert_eq!(family("sine"), "sine");
    }
}
