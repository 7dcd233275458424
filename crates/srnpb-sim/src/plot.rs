//! Figures: plotters' SVG backend (no system fonts needed), written atomically.

use crate::{Error, PathSpec, Result, Trajectory};
use plotters::prelude::*;
use std::path::Path;

/// One line of a chart.
pub struct Series<'a> {
    /// Legend entry.
    pub name: &'a str,
    /// (x, y) points in data units.
    pub points: &'a [[f64; 2]],
    /// Dashed rather than solid (e.g. predictions against solid true positions).
    pub dashed: bool,
}

const WIDTH: u32 = 800;
const HEIGHT: u32 = 600;
/// Pixels taken by the title, axis labels and margins, used to give equal axes equal scales.
const X_OVERHEAD: u32 = 80;
const Y_OVERHEAD: u32 = 90;

/// Colours of successive series; readable for the common forms of colour blindness.
const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Plot(e.to_string())
}

/// Data range of all finite points, padded by 5 %; (0..1, 0..1) when there are none.
fn ranges(series: &[Series], equal_axes: bool) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in series.iter().flat_map(|s| s.points) {
        if p[0].is_finite() && p[1].is_finite() {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |lo: f64, hi: f64| {
        let span = (hi - lo).max(1e-9 * lo.abs().max(hi.abs())).max(1e-12);
        (lo - 0.05 * span, hi + 0.05 * span)
    };
    let (mut xr, mut yr) = (pad(x0, x1), pad(y0, y1));
    if equal_axes {
        // Widen the narrower range so a metre is as long across as up.
        let (pw, ph) = (
            f64::from(WIDTH - X_OVERHEAD),
            f64::from(HEIGHT - Y_OVERHEAD),
        );
        let scale = ((xr.1 - xr.0) / pw).max((yr.1 - yr.0) / ph);
        let grow = |r: (f64, f64), px: f64| {
            let (mid, half) = (0.5 * (r.0 + r.1), 0.5 * scale * px);
            (mid - half, mid + half)
        };
        xr = grow(xr, pw);
        yr = grow(yr, ph);
    }
    (xr, yr)
}

/// A line chart of (x, y) series into an SVG file; `equal_axes` for top-down ground-plane views.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    equal_axes: bool,
) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let ((x0, x1), (y0, y1)) = ranges(series, equal_axes);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(plot_err)?;
        for (i, s) in series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let style = color.stroke_width(2);
            let pts = s
                .points
                .iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
                .map(|p| (p[0], p[1]));
            let anno = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                    .map_err(plot_err)?
            } else {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(plot_err)?
            };
            // Two pieces either way, so solid and dashed legends are of one type; dashed ones
            // leave a gap in the middle.
            let gap = if s.dashed { 3 } else { 0 };
            anno.label(s.name).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (10 - gap, 0)], color.stroke_width(2))
                    + PathElement::new(vec![(10 + gap, 0), (20, 0)], color.stroke_width(2))
            });
        }
        if series.iter().any(|s| !s.name.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(srnpb_core::write_atomic(path, svg.as_bytes())?)
}

/// Reference path and walked trajectory, top-down.
pub fn walk(path: &Path, traj: &Trajectory, reference: Option<&PathSpec>) -> Result<()> {
    let reference = reference.or(traj.meta.path.as_ref());
    let ref_pts = reference.map(|p| p.points(0.005)).unwrap_or_default();
    let walked = traj.xy();
    let mut series = Vec::with_capacity(2);
    if !ref_pts.is_empty() {
        series.push(Series {
            name: "reference path",
            points: &ref_pts,
            dashed: true,
        });
    }
    series.push(Series {
        name: "walked (torso)",
        points: &walked,
        dashed: false,
    });
    let title = match &traj.meta.preset {
        Some(p) => format!("walk: {p} ({} samples)", traj.len()),
        None => format!("walk ({} samples)", traj.len()),
    };
    line_chart(path, &title, "x (m)", "y (m)", &series, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_is_an_svg_with_both_series() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.svg");
        let a = [[0.0, 0.0], [1.0, 0.5], [2.0, f64::NAN], [3.0, 0.2]];
        let b = [[0.0, 1.0], [3.0, -1.0]];
        line_chart(
            &p,
            "title here",
            "x (m)",
            "y (m)",
            &[
                Series {
                    name: "solid",
                    points: &a,
                    dashed: false,
                },
                Series {
                    name: "dashed one",
                    points: &b,
                    dashed: true,
                },
            ],
            false,
        )
        .unwrap();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        for w in ["title here", "solid", "dashed one", "x (m)"] {
            assert!(s.contains(w), "{w}");
        }
        // Empty and degenerate inputs draw an empty chart rather than failing.
        line_chart(&p, "empty", "", "", &[], true).unwrap();
        let one = [[1.0, 1.0]];
        line_chart(
            &p,
            "one",
            "",
            "",
            &[Series {
                name: "",
                points: &one,
                dashed: false,
            }],
            true,
        )
        .unwrap();
        // An unwritable target is an I/O error naming the path.
        let bad = dir.path().join("no/such/dir/c.svg");
        let e = line_chart(&bad, "t", "", "", &[], false).unwrap_err();
        assert!(
            matches!(e, Error::Io { ref path, .. } if path == &bad),
            "{e}"
        );
    }

    #[test]
    fn equal_axes_have_equal_scales() {
        let a = [[0.0, 0.0], [1.0, 0.1]];
        let ((x0, x1), (y0, y1)) = ranges(
            &[Series {
                name: "",
                points: &a,
                dashed: false,
            }],
            true,
        );
        let sx = (x1 - x0) / f64::from(WIDTH - X_OVERHEAD);
        let sy = (y1 - y0) / f64::from(HEIGHT - Y_OVERHEAD);
        assert!((sx - sy).abs() < 1e-12 && x0 < 0.0 && x1 > 1.0 && y0 < -0.3);
    }
}
