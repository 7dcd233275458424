//! Reference paths in the floor plane (metres, starting at (0, 0)) and the paper's presets.

use crate::waypoints;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// Direction of a turn, seen from above (z up): left is counter-clockwise (the default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Turn {
    /// Counter-clockwise.
    #[default]
    Left,
    /// Clockwise.
    Right,
}

/// A reference path starting at (0, 0).
///
/// Standalone, a `Sine` runs along +x (`length` is its extent in x), a `HalfCircle` starts
/// heading +x, a `Line` heads `heading` radians from +x, and `Waypoints` keep their own
/// orientation, moved so that their first point is (0, 0). In JSON, `turn` defaults to `left`
/// and `heading` to 0. In a `Composite` every segment is
/// rotated so that it starts at the previous segment's end, tangent to its end heading (a smooth
/// join the walker can follow); only the first segment keeps its own orientation, so a `Line`'s
/// `heading` matters only there ([`PathSpec::check_given`] refuses one given elsewhere).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PathSpec {
    /// y = amplitude * sin(wavenumber * x) for x in [0, length].
    Sine {
        /// Metres.
        amplitude: f64,
        /// Radians per metre.
        wavenumber: f64,
        /// Extent along x, metres.
        length: f64,
    },
    /// Half a circle of `radius` metres, turning `turn`.
    HalfCircle {
        /// Metres.
        radius: f64,
        /// Direction of the turn (default left).
        #[serde(default)]
        turn: Turn,
    },
    /// A straight line of `length` metres heading `heading` radians (0 = +x, counter-clockwise).
    Line {
        /// Metres.
        length: f64,
        /// Radians (default 0).
        #[serde(default)]
        heading: f64,
    },
    /// Any polyline, e.g. a recorded or generated trajectory (metres). The walker follows the
    /// nearest path it can walk: smoothed over [`crate::WAYPOINT_SMOOTHING`] metres and
    /// rounded wherever it turns tighter than [`MIN_TURN_RADIUS`] (a square's corners become
    /// fillets of about that radius); ends stay put. At least two distinct, finite points;
    /// a polyline that doubles straight back is refused.
    Waypoints {
        /// Positions in order, `[x, y]` metres.
        points: Vec<[f64; 2]>,
    },
    /// Segments joined end to start.
    Composite {
        /// At least one segment.
        segments: Vec<PathSpec>,
    },
}

/// The preset names: the paper's trained walks and their untrained variants.
pub const PRESETS: [&str; 6] = ["sine", "circle", "line", "sine2", "circle2", "line2"];

/// Tightest radius of curvature the walker can follow, metres (it walked r = 0.30 m cleanly;
/// tighter turns need more stride asymmetry than the gait has).
pub const MIN_TURN_RADIUS: f64 = 0.25;

/// Longest path accepted, metres, so a typo cannot start an hour-long simulation.
pub const MAX_PATH_LENGTH: f64 = 100.0;

/// Fallback spacing for `points` when given a non-positive or non-finite one.
const DEFAULT_SPACING: f64 = 0.01;
/// Smallest spacing honoured by `points`, so the output stays bounded.
const MIN_SPACING: f64 = 1e-4;
/// Steps of the smoothed waypoint curve (1 cm each) over which its end headings are taken.
const CHORD_STEPS: usize = 5;
/// Integration step of the sine's arc length, metres of x.
const SINE_DX: f64 = 1e-4;

/// A pose in the plane: position and heading.
#[derive(Clone, Copy, Debug)]
struct Pose {
    x: f64,
    y: f64,
    heading: f64,
}

impl Pose {
    /// Map a point of a segment's local frame into the world.
    fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.heading.sin_cos();
        [self.x + c * p[0] - s * p[1], self.y + s * p[0] + c * p[1]]
    }
}

impl PathSpec {
    /// The named preset (see [`PRESETS`]).
    ///
    /// Lengths follow the paper's Fig. 2 (walks of about 1 to 1.2 m from (0, 0)): the sines run
    /// 1.2 m along x (Fig. 2a's x range; arc 1.43 m for `sine`, 1.67 m for `sine2`), the lines are
    /// 1.0 m (Fig. 2c; `line` heads +y as there, `line2` 45 degrees between), the half circles
    /// are complete (arc 1.79 m for r = 0.57, 0.94 m for r = 0.30).
    pub fn preset(name: &str) -> Result<PathSpec> {
        Ok(match name {
            "sine" => PathSpec::Sine {
                amplitude: 0.5,
                wavenumber: 2.0 * PI / 3.0,
                length: 1.2,
            },
            "circle" => PathSpec::HalfCircle {
                radius: 0.57,
                turn: Turn::Left,
            },
            "line" => PathSpec::Line {
                length: 1.0,
                heading: FRAC_PI_2,
            },
            "sine2" => PathSpec::Sine {
                amplitude: 1.0,
                wavenumber: FRAC_PI_2,
                length: 1.2,
            },
            "circle2" => PathSpec::HalfCircle {
                radius: 0.3,
                turn: Turn::Left,
            },
            "line2" => PathSpec::Line {
                length: 1.0,
                heading: FRAC_PI_4,
            },
            _ => return Err(Error::UnknownPreset(name.to_string())),
        })
    }

    /// [`PathSpec::validate`] for a spec a user wrote (CLI, Python): also refuses a `heading`
    /// that a composite would ignore (any but the first segment's), so it is not silently
    /// dropped. Compositions of presets in code, which join walks that set out at their own
    /// headings, are validated without it.
    pub fn check_given(&self) -> Result<()> {
        self.validate()?;
        self.refuse_ignored_headings("")
    }

    fn refuse_ignored_headings(&self, at: &str) -> Result<()> {
        let PathSpec::Composite { segments } = self else {
            return Ok(());
        };
        for (i, s) in segments.iter().enumerate() {
            let here = format!("{at}segments[{i}].");
            if i > 0 && s.own_heading() != 0.0 {
                return Err(Error::InvalidPath(format!(
                    "{here}heading = {:?} would be ignored: a segment after the first continues \
                     the previous one's end heading; remove it, or turn with a half_circle or \
                     waypoints",
                    s.own_heading()
                )));
            }
            s.refuse_ignored_headings(&here)?;
        }
        Ok(())
    }

    /// Check every field: positive finite sizes, a non-empty composite, no turn tighter than
    /// [`MIN_TURN_RADIUS`], total length at most [`MAX_PATH_LENGTH`].
    pub fn validate(&self) -> Result<()> {
        self.validate_fields("")?;
        let len = self.arc_length();
        if len > MAX_PATH_LENGTH {
            return Err(Error::InvalidPath(format!(
                "path is {len:?} m long, more than the {MAX_PATH_LENGTH} m accepted"
            )));
        }
        Ok(())
    }

    fn validate_fields(&self, at: &str) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidPath(format!(
                    "{at}{name} = {v:?} must be positive and finite"
                )))
            }
        };
        match self {
            PathSpec::Sine {
                amplitude,
                wavenumber,
                length,
            } => {
                positive("amplitude", *amplitude)?;
                positive("wavenumber", *wavenumber)?;
                positive("length", *length)?;
                // Curvature A k^2 |sin kx| / (1 + (A k cos kx)^2)^1.5 grows from 0 to the first
                // crest (k x = pi/2), where it is largest; a shorter sine peaks at its end.
                let x = length.min(FRAC_PI_2 / wavenumber);
                let (sin, cos) = (wavenumber * x).sin_cos();
                let slope = amplitude * wavenumber * cos;
                let curvature =
                    amplitude * wavenumber * wavenumber * sin / (1.0 + slope * slope).powf(1.5);
                let radius = 1.0 / curvature;
                if radius < MIN_TURN_RADIUS {
                    return Err(Error::InvalidPath(format!(
                        "{at}sine with amplitude = {amplitude:?}, wavenumber = {wavenumber:?} and \
                         length = {length:?} turns with radius {radius:.3} m, tighter than the \
                         walker's {MIN_TURN_RADIUS} m"
                    )));
                }
                Ok(())
            }
            PathSpec::HalfCircle { radius, .. } => {
                positive("radius", *radius)?;
                if *radius < MIN_TURN_RADIUS {
                    return Err(Error::InvalidPath(format!(
                        "{at}radius = {radius:?} is tighter than the walker can turn \
                         ({MIN_TURN_RADIUS} m)"
                    )));
                }
                Ok(())
            }
            PathSpec::Line { length, heading } => {
                positive("length", *length)?;
                if !heading.is_finite() {
                    return Err(Error::InvalidPath(format!(
                        "{at}heading = {heading:?} must be finite"
                    )));
                }
                Ok(())
            }
            PathSpec::Waypoints { points } => {
                waypoints::curve(points).map_err(|e| match e {
                    Error::InvalidPath(m) => Error::InvalidPath(format!("{at}{m}")),
                    e => e,
                })?;
                Ok(())
            }
            PathSpec::Composite { segments } => {
                if segments.is_empty() {
                    return Err(Error::InvalidPath(format!("{at}composite has no segments")));
                }
                for (i, s) in segments.iter().enumerate() {
                    s.validate_fields(&format!("{at}segments[{i}]."))?;
                }
                Ok(())
            }
        }
    }

    /// The `heading` a path's first `Line` asks for (0 for other kinds): what a composite
    /// honours only at its very start.
    fn own_heading(&self) -> f64 {
        match self {
            PathSpec::Line { heading, .. } => *heading,
            PathSpec::Composite { segments } => segments.first().map_or(0.0, PathSpec::own_heading),
            _ => 0.0,
        }
    }

    /// Heading of the path's tangent at its start, radians.
    pub fn start_heading(&self) -> f64 {
        match self {
            PathSpec::Sine {
                amplitude,
                wavenumber,
                ..
            } => (amplitude * wavenumber).atan(),
            PathSpec::HalfCircle { .. } => 0.0,
            PathSpec::Line { heading, .. } => *heading,
            PathSpec::Waypoints { points } => waypoints::curve(points).map_or(0.0, |c| {
                let to = c[CHORD_STEPS.min(c.len() - 1)];
                to[1].atan2(to[0])
            }),
            PathSpec::Composite { segments } => {
                segments.first().map_or(0.0, PathSpec::start_heading)
            }
        }
    }

    /// Heading of the tangent at the end, in the segment's own frame (start at the origin).
    fn local_end_heading(&self) -> f64 {
        match self {
            PathSpec::Sine {
                amplitude,
                wavenumber,
                length,
            } => (amplitude * wavenumber * (wavenumber * length).cos()).atan(),
            PathSpec::HalfCircle { turn, .. } => match turn {
                Turn::Left => PI,
                Turn::Right => -PI,
            },
            PathSpec::Line { heading, .. } => *heading,
            PathSpec::Waypoints { points } => waypoints::curve(points).map_or(0.0, |c| {
                let (a, b) = (c[c.len().saturating_sub(CHORD_STEPS + 1)], c[c.len() - 1]);
                (b[1] - a[1]).atan2(b[0] - a[0])
            }),
            // Composites are traced segment by segment; see `trace`.
            PathSpec::Composite { .. } => 0.0,
        }
    }

    /// Length of the path along its course, metres (approximate for sines).
    pub fn arc_length(&self) -> f64 {
        match self {
            PathSpec::Sine {
                amplitude,
                wavenumber,
                length,
            } => {
                // Simpson's rule on sqrt(1 + y'^2); 200 panels is far below a millimetre of
                // error for any path the walker can follow.
                let n = 200;
                let h = length / n as f64;
                let f = |x: f64| {
                    (1.0 + (amplitude * wavenumber * (wavenumber * x).cos()).powi(2)).sqrt()
                };
                let mut sum = f(0.0) + f(*length);
                for i in 1..n {
                    sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
                }
                sum * h / 3.0
            }
            PathSpec::HalfCircle { radius, .. } => PI * radius,
            PathSpec::Line { length, .. } => *length,
            PathSpec::Waypoints { points } => {
                waypoints::curve(points).map_or(0.0, |c| waypoints::arc(&c))
            }
            PathSpec::Composite { segments } => segments.iter().map(PathSpec::arc_length).sum(),
        }
    }

    /// The reference polyline: points about `spacing` metres apart along the path, from (0, 0)
    /// to the exact end point. A non-positive or non-finite `spacing` falls back to 1 cm, and
    /// spacings below 0.1 mm are raised to it. Meant for valid paths; on an invalid one it
    /// returns whatever points its fields give (possibly just the start), never panicking.
    pub fn points(&self, spacing: f64) -> Vec<[f64; 2]> {
        let spacing = if spacing.is_finite() && spacing > 0.0 {
            spacing.max(MIN_SPACING)
        } else {
            DEFAULT_SPACING
        };
        let mut out = vec![[0.0, 0.0]];
        let total = self.arc_length();
        if !(total.is_finite() && total <= MAX_PATH_LENGTH) {
            return out;
        }
        out.reserve((total / spacing) as usize + 2);
        let start = Pose {
            x: 0.0,
            y: 0.0,
            heading: 0.0,
        };
        self.trace(spacing, start, true, &mut out);
        out
    }

    /// Append this path's points after the pose's position (which is already in `out`) and
    /// return the end pose. `own_frame`: keep the segment's own orientation (first segment)
    /// rather than turning its start tangent onto `pose.heading`.
    fn trace(&self, spacing: f64, pose: Pose, own_frame: bool, out: &mut Vec<[f64; 2]>) -> Pose {
        if let PathSpec::Composite { segments } = self {
            let mut p = pose;
            for (i, s) in segments.iter().enumerate() {
                p = s.trace(spacing, p, own_frame && i == 0, out);
            }
            return p;
        }
        let frame = Pose {
            heading: if own_frame {
                pose.heading
            } else {
                pose.heading - self.start_heading()
            },
            ..pose
        };
        let mut push = |p: [f64; 2]| out.push(frame.apply(p));
        match self {
            PathSpec::Sine {
                amplitude,
                wavenumber,
                length,
            } => {
                let (a, k) = (*amplitude, *wavenumber);
                let y = |x: f64| a * (k * x).sin();
                let slope = |x: f64| a * k * (k * x).cos();
                let steps = (length / SINE_DX).ceil().max(1.0) as usize;
                let dx = length / steps as f64;
                // Equal gaps of at most `spacing` along the arc.
                let total = self.arc_length();
                let gap = total / (total / spacing).ceil().max(1.0);
                let (mut arc, mut next) = (0.0, gap);
                for i in 0..steps {
                    let x0 = i as f64 * dx;
                    let xm = x0 + 0.5 * dx;
                    arc += dx * (1.0 + slope(xm).powi(2)).sqrt();
                    let x1 = (i + 1) as f64 * dx;
                    // Emit just before the gap would exceed `spacing`; leave a short last
                    // stretch to the exact end point.
                    let ahead = dx * (1.0 + slope(xm + dx).powi(2)).sqrt();
                    if arc + ahead > next && total - arc > 0.5 * gap {
                        push([x1, y(x1)]);
                        next += gap;
                    }
                }
                push([*length, y(*length)]);
            }
            PathSpec::HalfCircle { radius, turn } => {
                let n = (PI * radius / spacing).ceil().max(1.0) as usize;
                let sign = if *turn == Turn::Left { 1.0 } else { -1.0 };
                for i in 1..=n {
                    let phi = PI * i as f64 / n as f64;
                    push([radius * phi.sin(), sign * radius * (1.0 - phi.cos())]);
                }
            }
            PathSpec::Line { length, heading } => {
                let n = (length / spacing).ceil().max(1.0) as usize;
                let (s, c) = heading.sin_cos();
                for i in 1..=n {
                    let d = length * i as f64 / n as f64;
                    push([c * d, s * d]);
                }
            }
            PathSpec::Waypoints { points } => {
                if let Ok(c) = waypoints::curve(points) {
                    for w in c.windows(2) {
                        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                        let n = (len / spacing).ceil().max(1.0) as usize;
                        for i in 1..=n {
                            let f = i as f64 / n as f64;
                            push([
                                w[0][0] + f * (w[1][0] - w[0][0]),
                                w[0][1] + f * (w[1][1] - w[0][1]),
                            ]);
                        }
                    }
                }
            }
            // Traced segment by segment above.
            PathSpec::Composite { .. } => {}
        }
        let end = *out.last().unwrap_or(&[pose.x, pose.y]);
        Pose {
            x: end[0],
            y: end[1],
            heading: frame.heading + self.local_end_heading(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    #[test]
    fn presets_start_at_origin_and_end_where_expected() {
        for name in PRESETS {
            let p = PathSpec::preset(name).unwrap();
            p.validate().unwrap();
            let pts = p.points(0.01);
            assert_eq!(pts[0], [0.0, 0.0], "{name}");
            let len = p.arc_length();
            assert!(
                (1.0..=1.8).contains(&len) || name == "circle2",
                "{name}: {len}"
            );
        }
        let c = PathSpec::preset("circle").unwrap().points(0.01);
        assert!(dist(*c.last().unwrap(), [0.0, 1.14]) < 1e-9);
        let s = PathSpec::preset("sine").unwrap().points(0.01);
        let end = *s.last().unwrap();
        assert!((end[0] - 1.2).abs() < 1e-12);
        assert!((end[1] - 0.5 * (2.0 * PI / 3.0 * 1.2).sin()).abs() < 1e-12);
        let l = PathSpec::preset("line").unwrap().points(0.01);
        assert!(dist(*l.last().unwrap(), [0.0, 1.0]) < 1e-12);
        assert!(
            matches!(PathSpec::preset("zigzag"), Err(Error::UnknownPreset(n)) if n == "zigzag")
        );
    }

    #[test]
    fn points_are_evenly_spaced_and_on_the_curve() {
        for name in PRESETS {
            let pts = PathSpec::preset(name).unwrap().points(0.02);
            for w in pts.windows(2) {
                let d = dist(w[0], w[1]);
                assert!(d <= 0.0201 && d > 1e-6, "{name}: gap {d}");
            }
        }
        let pts = PathSpec::preset("sine").unwrap().points(0.02);
        for p in &pts {
            assert!((p[1] - 0.5 * (2.0 * PI / 3.0 * p[0]).sin()).abs() < 1e-12);
        }
        let arc: f64 = pts.windows(2).map(|w| dist(w[0], w[1])).sum();
        let exact = PathSpec::preset("sine").unwrap().arc_length();
        assert!((arc - exact).abs() < 2e-3, "{arc} vs {exact}");
        assert!((exact - 1.43121).abs() < 1e-4, "{exact}");
    }

    #[test]
    fn composite_joins_smoothly() {
        let p = PathSpec::Composite {
            segments: vec![
                PathSpec::Line {
                    length: 0.5,
                    heading: 0.0,
                },
                PathSpec::HalfCircle {
                    radius: 0.3,
                    turn: Turn::Left,
                },
                PathSpec::Line {
                    length: 0.5,
                    heading: 0.0,
                },
            ],
        };
        p.validate().unwrap();
        // A heading after the first segment would be ignored: refused, by its place.
        let mut turned = p.clone();
        if let PathSpec::Composite { segments } = &mut turned {
            segments[2] = PathSpec::Line {
                length: 0.5,
                heading: 1.0,
            };
        }
        turned.validate().unwrap();
        let e = turned.check_given().unwrap_err().to_string();
        assert!(
            e.contains("segments[2].heading = 1.0 would be ignored"),
            "{e}"
        );
        let pts = p.points(0.01);
        // Out 0.5 along x, around a half circle to (0.5, 0.6), back 0.5 along -x.
        assert!(
            dist(*pts.last().unwrap(), [0.0, 0.6]) < 1e-9,
            "{:?}",
            pts.last()
        );
        assert!((p.arc_length() - (1.0 + PI * 0.3)).abs() < 1e-12);
        for w in pts.windows(2) {
            assert!(dist(w[0], w[1]) <= 0.0101);
        }
        // A sine after a line starts tangent to it.
        let q = PathSpec::Composite {
            segments: vec![
                PathSpec::Line {
                    length: 0.2,
                    heading: 0.0,
                },
                PathSpec::Sine {
                    amplitude: 0.2,
                    wavenumber: 2.0,
                    length: 0.5,
                },
            ],
        };
        let pts = q.points(0.001);
        let i = pts.iter().position(|p| p[0] > 0.2 + 1e-9).unwrap();
        let dir = (pts[i + 1][1] - pts[i][1]).atan2(pts[i + 1][0] - pts[i][0]);
        assert!(dir.abs() < 0.01, "{dir}");
    }

    #[test]
    fn bad_paths_are_refused_by_name() {
        let err = |p: PathSpec| p.validate().unwrap_err().to_string();
        let e = err(PathSpec::HalfCircle {
            radius: -1.0,
            turn: Turn::Right,
        });
        assert!(e.contains("radius = -1"), "{e}");
        let e = err(PathSpec::HalfCircle {
            radius: 0.1,
            turn: Turn::Right,
        });
        assert!(e.contains("tighter"), "{e}");
        let e = err(PathSpec::Sine {
            amplitude: f64::NAN,
            wavenumber: 1.0,
            length: 1.0,
        });
        assert!(e.contains("amplitude = NaN"), "{e}");
        let e = err(PathSpec::Sine {
            amplitude: 1.0,
            wavenumber: 4.0,
            length: 1.0,
        });
        assert!(e.contains("radius 0.062 m"), "{e}");
        // The same sine stopped before its crest turns gently enough.
        PathSpec::Sine {
            amplitude: 1.0,
            wavenumber: 4.0,
            length: 0.05,
        }
        .validate()
        .unwrap();
        let e = err(PathSpec::Line {
            length: 0.0,
            heading: 0.0,
        });
        assert!(e.contains("length = 0"), "{e}");
        let e = err(PathSpec::Line {
            length: 1.0,
            heading: f64::INFINITY,
        });
        assert!(e.contains("heading = inf"), "{e}");
        let e = err(PathSpec::Composite { segments: vec![] });
        assert!(e.contains("no segments"), "{e}");
        let e = err(PathSpec::Composite {
            segments: vec![
                PathSpec::Line {
                    length: 1.0,
                    heading: 0.0,
                },
                PathSpec::Line {
                    length: -2.0,
                    heading: 0.0,
                },
            ],
        });
        assert!(e.contains("segments[1].length = -2"), "{e}");
        let e = err(PathSpec::Line {
            length: 1e6,
            heading: 0.0,
        });
        assert!(e.contains("more than"), "{e}");
        // Invalid paths and spacings never panic in points().
        let p = PathSpec::Line {
            length: f64::NAN,
            heading: 0.0,
        };
        assert_eq!(p.points(0.01), vec![[0.0, 0.0]]);
        assert!(PathSpec::preset("line").unwrap().points(-1.0).len() > 50);
        assert!(PathSpec::preset("line").unwrap().points(f64::NAN).len() > 50);
    }

    #[test]
    fn serde_matches_the_python_dicts() {
        let s = serde_json::to_string(&PathSpec::preset("circle").unwrap()).unwrap();
        assert_eq!(s, r#"{"kind":"half_circle","radius":0.57,"turn":"left"}"#);
        let p: PathSpec = serde_json::from_str(
            r#"{"kind":"composite","segments":[{"kind":"sine","amplitude":0.5,"wavenumber":2.094,"length":1.2},{"kind":"line","length":1.0,"heading":0.0}]}"#,
        )
        .unwrap();
        assert!(matches!(p, PathSpec::Composite { ref segments } if segments.len() == 2));
    }

    #[test]
    fn json_defaults_and_waypoints() {
        let c: PathSpec = serde_json::from_str(r#"{"kind":"half_circle","radius":0.4}"#).unwrap();
        assert_eq!(
            c,
            PathSpec::HalfCircle {
                radius: 0.4,
                turn: Turn::Left
            }
        );
        let l: PathSpec = serde_json::from_str(r#"{"kind":"line","length":0.7}"#).unwrap();
        assert_eq!(
            l,
            PathSpec::Line {
                length: 0.7,
                heading: 0.0
            }
        );
        let w: PathSpec =
            serde_json::from_str(r#"{"kind":"waypoints","points":[[2,1],[2,2]]}"#).unwrap();
        w.validate().unwrap();
        assert!((w.start_heading() - FRAC_PI_2).abs() < 1e-12);
        assert!((w.arc_length() - 1.0).abs() < 1e-9);
        let pts = w.points(0.005);
        assert_eq!(pts[0], [0.0, 0.0]);
        assert!(dist(*pts.last().unwrap(), [0.0, 1.0]) < 1e-12);
        for g in pts.windows(2) {
            assert!(dist(g[0], g[1]) <= 0.005 + 1e-12);
        }
        // In a composite, waypoints turn onto the previous segment's end heading like the others.
        let q = PathSpec::Composite {
            segments: vec![
                PathSpec::Line {
                    length: 0.5,
                    heading: 0.0,
                },
                w,
            ],
        };
        assert!(dist(*q.points(0.01).last().unwrap(), [1.5, 0.0]) < 1e-9);
        let e = PathSpec::Composite {
            segments: vec![PathSpec::Waypoints {
                points: vec![[0.0, 0.0]],
            }],
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("segments[0].waypoints: need at least 2 points"),
            "{e}"
        );
    }
}
