//! The x, y columns of a simulator CSV, for the measuring examples (a panic names a bad file:
//! these are developer tools; the library's reader is `srnpb_sim::Trajectory::read_csv`).

use srnpb_core::Sequence;

/// Reads the `x` and `y` columns of `path`, skipping `# ` comment lines.
pub fn read_csv(path: &std::path::Path) -> Sequence {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim() == name)
            .expect("x and y columns")
    };
    let (cx, cy) = (col("x"), col("y"));
    let rows: Vec<[f64; 2]> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            [f[cx].trim().parse().unwrap(), f[cy].trim().parse().unwrap()]
        })
        .collect();
    Sequence::from_xy(&rows).unwrap()
}
