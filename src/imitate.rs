//! Imitation: walker B watches walker A's walk, recognises it, generates the pattern from the
//! recognised PB at its own start pose, walks that plan in rapier, and is scored in A's frame.
//!
//! ```no_run
//! use srnpb::imitate::{ImitationOptions, imitate};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let model = srnpb::Model::load("model.json")?;
//! let seen = srnpb::sim::simulate_preset("circle", &Default::default())?;
//! let done = imitate(&model, &srnpb::Sequence::from_xy(&seen.xy())?, &ImitationOptions::default())?;
//! println!("{} imitated, {:.3} m mean distance", done.label, done.act.score.mean_dist);
//! # Ok(()) }
//! ```

use srnpb_core::{Cancel, Model, PbChoice, RecogniserOptions, Recognition, Sequence};
use srnpb_sim::{PathSpec, WalkerOptions, simulate_with};

/// What can go wrong: the network side (bad input, model) or the walker (bad plan, a fall).
#[derive(thiserror::Error, Debug)]
pub enum Error {
    /// From recognition or generation.
    #[error(transparent)]
    Core(#[from] srnpb_core::Error),
    /// From walking the plan.
    #[error(transparent)]
    Sim(#[from] srnpb_sim::Error),
    /// The observed walk or an option cannot be imitated (the message says why).
    #[error("cannot imitate: {0}")]
    Input(String),
}

/// Result with the imitation [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Distance over which a walk's start heading is taken, metres: about a gait cycle (0.084 m), so
/// the torso's sway averages out of the chord.
pub const HEADING_CHORD: f64 = 0.08;
/// Largest start coordinate (m) and heading (rad) B takes: at 1e17 m a double's step is 16 m.
pub const MAX_START: f64 = 1e6;
/// Distance of walker B's default start from A's, metres (to A's right), turned 90 degrees left.
pub const DEFAULT_OFFSET: f64 = 1.0;

/// A pose in the floor plane: position (m) and heading (radians from +x, counter-clockwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Radians.
    pub heading: f64,
}

/// How B imitates.
#[derive(Clone, Debug, Default)]
pub struct ImitationOptions {
    /// B's start pose in A's frame; None: [`DEFAULT_OFFSET`] to the right of A's start, turned
    /// 90 degrees left of A's start heading.
    pub start: Option<Pose>,
    /// B's walker (its seed, sway, gait).
    pub walker: WalkerOptions,
    /// Recognition settings (None: the model's).
    pub recogniser: RecogniserOptions,
}

/// How closely B's walk, moved onto A's start pose, follows A's (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Score {
    /// Mean distance from each of B's samples to A's walked path.
    pub mean_dist: f64,
    /// Distance between the two end points.
    pub end_error: f64,
    /// B's course length over A's (both measured over gait-cycle chords, so sway cancels).
    pub length_ratio: f64,
}

/// One plan walked by B.
#[derive(Clone, Debug)]
pub struct Enactment {
    /// B's start pose, in A's frame.
    pub start: Pose,
    /// The generated plan in A's frame, starting at B's pose (the first rows are A's own start,
    /// moved there: they warmed the network's context up).
    pub plan: Sequence,
    /// B's walked trajectory in A's frame.
    pub walked: Sequence,
    /// B's walk scored against A's after aligning the start poses.
    pub score: Score,
}

/// The whole loop: what B recognised and what it did.
#[derive(Clone, Debug)]
pub struct Imitation {
    /// Online recognition of A's walk.
    pub recognition: Recognition,
    /// The last PB recognised (B generates from it when the model has no course networks).
    pub pb: Vec<f64>,
    /// The label recognised at the walk's last row, by the recogniser's label rule.
    pub label: String,
    /// The plan B walked and how it did.
    pub act: Enactment,
}

/// Recognise `observed` (A's walk, at the model's sample period), then [`enact`] the last PB,
/// or, when the model has course networks, the course PBs fitted to the walk
/// ([`Model::fit_course`]).
pub fn imitate(model: &Model, observed: &Sequence, opts: &ImitationOptions) -> Result<Imitation> {
    imitate_with(model, observed, opts, &Cancel::NEVER)
}

/// [`imitate`] that stops with a `Cancelled` error when `cancel` asks (recognition, the fit,
/// generation and the walk all check it).
pub fn imitate_with(
    model: &Model,
    observed: &Sequence,
    opts: &ImitationOptions,
    cancel: &Cancel,
) -> Result<Imitation> {
    check_walk(model, observed)?;
    let recognition = model.recognise_with(observed, &opts.recogniser, cancel)?;
    let n_pb = recognition.n_pb;
    let pb = recognition.pb[recognition.pb.len() - n_pb..].to_vec();
    // The label the recogniser's rule named at the last row (the walk has at least one row).
    let label = model.labels()[recognition.labels[recognition.labels.len() - 1]].clone();
    // The course networks' PBs are fitted to the whole walk: a walk between the trained
    // patterns is walked as itself.
    let plan_pb = if model.has_course_networks() {
        PbChoice::Course(
            model
                .fit_course_with(observed, model.primer_rows(observed.len()), cancel)?
                .pbs,
        )
    } else {
        PbChoice::Vector(pb.clone())
    };
    let act = enact_with(model, observed, &plan_pb, opts, cancel)?;
    Ok(Imitation {
        recognition,
        pb,
        label,
        act,
    })
}

/// Generate from `pb` at B's pose, let B walk it, score it against `observed` (A's walk).
///
/// The network is primed with A's first rows (as many as the recogniser's window), generates as
/// many rows as A walked and stops once the plan is as long as A's course; the plan is moved
/// rigidly from A's start pose to B's, walked by B as a waypoints path, and B's walk moved back.
pub fn enact(
    model: &Model,
    observed: &Sequence,
    pb: &PbChoice,
    opts: &ImitationOptions,
) -> Result<Enactment> {
    enact_with(model, observed, pb, opts, &Cancel::NEVER)
}

/// [`enact`] that stops with a `Cancelled` error when `cancel` asks.
pub fn enact_with(
    model: &Model,
    observed: &Sequence,
    pb: &PbChoice,
    opts: &ImitationOptions,
    cancel: &Cancel,
) -> Result<Enactment> {
    check_walk(model, observed)?;
    // Bad walker options are named before anything is generated or planned.
    opts.walker.validate()?;
    let seen = rows(observed);
    let a0 = start_pose(&seen)?;
    let start = match opts.start {
        Some(p) if [p.x, p.y, p.heading].iter().all(|v| v.abs() <= MAX_START) => p,
        Some(p) => {
            return Err(Error::Input(format!(
                "start pose ({:?}, {:?}, {:?}) is not finite or beyond ±{MAX_START:e} (m, m, \
                 rad): that far out a walk keeps too few digits for its centimetres",
                p.x, p.y, p.heading
            )));
        }
        None => {
            let right = a0.heading - std::f64::consts::FRAC_PI_2;
            Pose {
                x: a0.x + DEFAULT_OFFSET * right.cos(),
                y: a0.y + DEFAULT_OFFSET * right.sin(),
                heading: a0.heading + std::f64::consts::FRAC_PI_2,
            }
        }
    };
    let n = seen.len();
    let primed = model.primer_rows(observed.len());
    let primer = Sequence::new(2, observed.as_slice()[..2 * primed].to_vec())?;
    let generated = model.generate_with(pb, n - primed, &primer, cancel)?;
    let mut plan_a = seen[..primed].to_vec();
    let target = course_length(&seen);
    for r in generated.as_slice().chunks_exact(2) {
        plan_a.push([r[0], r[1]]);
        if course_length(&plan_a) >= target {
            break;
        }
    }
    let to_b = Frame::between(a0, start);
    let plan: Vec<[f64; 2]> = plan_a.iter().map(|&p| to_b.apply(p)).collect();
    let walk = simulate_with(
        &PathSpec::Waypoints {
            points: plan.clone(),
        },
        &opts.walker,
        cancel,
    )?;
    // The waypoints path starts at (0, 0): the plan's first point.
    let walked: Vec<[f64; 2]> = walk
        .xy()
        .iter()
        .map(|p| [p[0] + plan[0][0], p[1] + plan[0][1]])
        .collect();
    let back = Frame::between(start, a0);
    let walked_a: Vec<[f64; 2]> = walked.iter().map(|&p| back.apply(p)).collect();
    Ok(Enactment {
        start,
        plan: Sequence::from_xy(&plan)?,
        walked: Sequence::from_xy(&walked)?,
        score: score(&walked_a, &seen),
    })
}

/// B's walk (already in A's frame) against A's.
pub fn score(walked: &[[f64; 2]], seen: &[[f64; 2]]) -> Score {
    let mean_dist =
        walked.iter().map(|&p| to_polyline(p, seen)).sum::<f64>() / walked.len().max(1) as f64;
    let (b, a) = (walked[walked.len() - 1], seen[seen.len() - 1]);
    Score {
        mean_dist,
        end_error: (b[0] - a[0]).hypot(b[1] - a[1]),
        length_ratio: course_length(walked) / course_length(seen),
    }
}

fn check_walk(model: &Model, observed: &Sequence) -> Result<()> {
    if model.dim() != 2 || observed.dim() != 2 {
        return Err(Error::Input(format!(
            "imitation walks in the floor plane: the model and the walk need 2 columns (x, y), \
             got {} and {}",
            model.dim(),
            observed.dim()
        )));
    }
    if observed.len() < 3 {
        return Err(Error::Input(format!(
            "the observed walk has {} rows; at least 3 are needed",
            observed.len()
        )));
    }
    Ok(())
}

fn rows(seq: &Sequence) -> Vec<[f64; 2]> {
    seq.as_slice()
        .chunks_exact(2)
        .map(|r| [r[0], r[1]])
        .collect()
}

/// A walk's first position and the heading of its chord over [`HEADING_CHORD`] metres.
pub fn start_pose(walk: &[[f64; 2]]) -> Result<Pose> {
    let a = walk[0];
    let far = walk
        .iter()
        .find(|p| (p[0] - a[0]).hypot(p[1] - a[1]) >= HEADING_CHORD)
        .ok_or_else(|| {
            Error::Input(format!(
                "the observed walk never gets {HEADING_CHORD} m from its start: no direction to \
                 imitate"
            ))
        })?;
    Ok(Pose {
        x: a[0],
        y: a[1],
        heading: (far[1] - a[1]).atan2(far[0] - a[0]),
    })
}

/// Length of a walk's course: the sum of chords between points at least a gait cycle's distance
/// ([`HEADING_CHORD`]) apart, and the last point, so the torso's sway does not count.
pub fn course_length(walk: &[[f64; 2]]) -> f64 {
    let (mut total, mut at) = (0.0, walk[0]);
    for p in walk {
        let d = (p[0] - at[0]).hypot(p[1] - at[1]);
        if d >= HEADING_CHORD {
            total += d;
            at = *p;
        }
    }
    let last = walk[walk.len() - 1];
    total + (last[0] - at[0]).hypot(last[1] - at[1])
}

/// Distance from `p` to the polyline `line`.
fn to_polyline(p: [f64; 2], line: &[[f64; 2]]) -> f64 {
    if line.len() == 1 {
        return (p[0] - line[0][0]).hypot(p[1] - line[0][1]);
    }
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = (dx * dx + dy * dy).max(1e-24);
            let f = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0);
            (a[0] + f * dx - p[0]).hypot(a[1] + f * dy - p[1])
        })
        .fold(f64::INFINITY, f64::min)
}

/// The rigid motion taking one pose onto another.
struct Frame {
    from: Pose,
    to: Pose,
    sin: f64,
    cos: f64,
}

impl Frame {
    fn between(from: Pose, to: Pose) -> Frame {
        let (sin, cos) = (to.heading - from.heading).sin_cos();
        Frame { from, to, sin, cos }
    }

    fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (p[0] - self.from.x, p[1] - self.from.y);
        [
            self.to.x + self.cos * dx - self.sin * dy,
            self.to.y + self.sin * dx + self.cos * dy,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_poses_and_lengths() {
        let a = Pose {
            x: 1.0,
            y: 2.0,
            heading: 0.3,
        };
        let b = Pose {
            x: -1.0,
            y: 0.5,
            heading: 2.0,
        };
        let p = [1.7, 2.4];
        let q = Frame::between(b, a).apply(Frame::between(a, b).apply(p));
        assert!((q[0] - p[0]).abs() < 1e-12 && (q[1] - p[1]).abs() < 1e-12);
        assert_eq!(Frame::between(a, b).apply([1.0, 2.0]), [-1.0, 0.5]);
        // A swaying walk along +y: heading pi/2, course length 1 m whatever the sway.
        let walk: Vec<[f64; 2]> = (0..=400)
            .map(|i| {
                let y = i as f64 * 0.0025;
                [0.02 * (std::f64::consts::TAU * y / 0.084).sin(), y]
            })
            .collect();
        let pose = start_pose(&walk).unwrap();
        assert!(
            (pose.heading - std::f64::consts::FRAC_PI_2).abs() < 0.3,
            "{pose:?}"
        );
        let len = course_length(&walk);
        assert!((len - 1.0).abs() < 0.02, "{len}");
        let s = score(&walk, &walk);
        assert_eq!((s.mean_dist, s.end_error, s.length_ratio), (0.0, 0.0, 1.0));
        let e = start_pose(&[[0.0, 0.0], [0.01, 0.0]])
            .unwrap_err()
            .to_string();
        assert!(e.contains("never gets 0.08 m"), "{e}");
    }
}
