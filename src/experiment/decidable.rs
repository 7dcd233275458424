//! Which steps of a walk a windowed recogniser can be asked to label: a curve only once its path,
//! the sway averaged out, has left a straight line; a line once the first window is in.

use srnpb_core::Sequence;

/// A curve is decidable once its smoothed path lies this far off its chord (m).
pub const OFF_CHORD: f64 = 0.01;
/// The chord spans the smoothed path's last this many steps (fewer at a walk's start).
pub const CHORD_STEPS: usize = 100;

/// One gait period in samples (at least 1): the span that averages the sway out.
pub fn gait_samples(period: f64, sample: f64) -> usize {
    (period / sample).round().max(1.0) as usize
}

/// The trailing mean of the x, y path over `span` rows (fewer at the start).
pub fn smooth(seq: &Sequence, span: usize) -> Vec<[f64; 2]> {
    let span = span.max(1);
    let mut sum = [0.0; 2];
    (0..seq.len())
        .map(|t| {
            let r = seq.row(t);
            sum[0] += r[0];
            sum[1] += r[1];
            if t >= span {
                let old = seq.row(t - span);
                sum[0] -= old[0];
                sum[1] -= old[1];
            }
            let n = (t + 1).min(span) as f64;
            [sum[0] / n, sum[1] / n]
        })
        .collect()
}

/// Distance of `p` from the segment `a`-`b`.
fn off_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - s * dx).hypot(p[1] - a[1] - s * dy)
}

/// The first step t in `from..to` at which some point of the smoothed path over its last
/// [`CHORD_STEPS`] steps (none before `from`) lies [`OFF_CHORD`] or more off the chord to t.
pub fn first_curved(path: &[[f64; 2]], from: usize, to: usize) -> Option<usize> {
    (from..to.min(path.len())).find(|&t| {
        let a = t.saturating_sub(CHORD_STEPS).max(from);
        path[a..=t]
            .iter()
            .any(|&p| off_segment(p, path[a], path[t]) >= OFF_CHORD)
    })
}

/// The first decidable step of a walk recorded alone, of a curved family or not, with a gait
/// period of `gait` samples: after the first `window` steps, for a curve not before
/// [`first_curved`], for a line not before `line_from` ([`line_start`]); None if no step is.
pub fn decidable_start(
    seq: &Sequence,
    curved: bool,
    gait: usize,
    window: usize,
    line_from: usize,
) -> Option<usize> {
    let from = if curved {
        first_curved(&smooth(seq, gait), 0, seq.len())?.max(window)
    } else {
        window.max(line_from)
    };
    (from < seq.len()).then_some(from)
}

/// D, where a straight walk starts to count: the first decidable step of the trained sine
/// (recorded alone, gait `gait` samples), which walks straight until then, so that before D a
/// line and the start of a sine are one observation.
pub fn line_start(sine: &Sequence, gait: usize) -> Option<usize> {
    first_curved(&smooth(sine, gait), 0, sine.len())
}

/// The sample nearest to each point of `ends`, in order, each searched from the one before
/// (paths may cross later): of the first pass within `near` of it; None if the walk never
/// comes that near.
pub fn junctions(seq: &Sequence, ends: &[[f64; 2]], near: f64) -> Option<Vec<usize>> {
    let mut from = 0;
    ends.iter()
        .map(|end| {
            let dist = |t: usize| (seq.row(t)[0] - end[0]).hypot(seq.row(t)[1] - end[1]);
            let first = (from..seq.len()).find(|&t| dist(t) < near)?;
            let last = (first..seq.len())
                .find(|&t| dist(t) >= near)
                .unwrap_or(seq.len());
            from = (first..last)
                .min_by(|&a, &b| dist(a).total_cmp(&dist(b)))
                .unwrap_or(first);
            Some(from)
        })
        .collect()
}

/// Steps from `from` until the labels in `from..to` hold `want` for `hold` steps in a row (fewer
/// at `to`); None if they never do.
pub fn switch_after(
    labels: &[usize],
    want: usize,
    from: usize,
    to: usize,
    hold: usize,
) -> Option<usize> {
    let to = to.min(labels.len());
    (from..to)
        .find(|&t| labels[t..(t + hold).min(to)].iter().all(|&l| l == want))
        .map(|t| t - from)
}

/// Share of the steps from `from` on whose label is `want` (NaN with no such step).
pub fn share_from(labels: &[usize], want: Option<usize>, from: Option<usize>) -> f64 {
    let steps = from.and_then(|f| labels.get(f..)).unwrap_or(&[]);
    let hits = steps.iter().filter(|&&l| Some(l) == want).count();
    hits as f64 / steps.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A walk along `f(s)` at 3.2 mm per step with a 2 cm sway over a 25-step gait. It sways in
    /// full from its first step (a walk from rest does not), so a trailing mean of fewer rows
    /// than a gait does not cancel it: the tests count from the first full gait, row 25.
    fn walk(n: usize, f: impl Fn(f64) -> [f64; 2]) -> Sequence {
        let rows: Vec<[f64; 2]> = (0..n)
            .map(|t| {
                let s = 0.0032 * t as f64;
                let (p, q) = (f(s), f(s + 1e-6));
                let (tx, ty) = ((q[0] - p[0]) / 1e-6, (q[1] - p[1]) / 1e-6);
                let w = 0.02 * (std::f64::consts::TAU * t as f64 / 25.0).sin();
                [p[0] - ty * w, p[1] + tx * w]
            })
            .collect();
        Sequence::from_xy(&rows).unwrap()
    }

    #[test]
    fn a_swaying_line_never_becomes_decidable_as_a_curve() {
        let line = walk(600, |s| [s * 0.6, s * 0.8]);
        assert_eq!(first_curved(&smooth(&line, 25), 25, 600), None);
        // Without the smoothing the sway alone is a centimetre off the chord.
        assert!(first_curved(&smooth(&line, 1), 0, 600).is_some_and(|t| t < 30));
        assert_eq!(decidable_start(&line, false, 25, 30, 0), Some(30));
        assert_eq!(decidable_start(&line, false, 25, 30, 192), Some(192));
        assert_eq!(decidable_start(&line, false, 25, 30, 600), None);
    }

    #[test]
    fn an_arc_is_decidable_where_its_sagitta_reaches_a_centimetre() {
        // Radius 1 m: a chord of 100 steps (0.32 m of arc) has a sagitta of 12.8 mm, so the
        // smoothed path leaves its chord by 1 cm once the arc spans 2 * sqrt(2 r h - h^2) =
        // 0.283 m, i.e. 88.5 steps of the path.
        let r = 1.0;
        let arc = walk(400, |s| [r * (s / r).sin(), r * (1.0 - (s / r).cos())]);
        let h: f64 = OFF_CHORD;
        let steps = 2.0 * r * (h * (2.0 * r - h) / (r * r)).sqrt().asin() / 0.0032;
        let at = first_curved(&smooth(&arc, 25), 25, 400).unwrap();
        assert!(
            (at as f64 - 25.0 - steps).abs() <= 2.0,
            "decidable at {at}, geometry says 25 + {steps:.1}"
        );
        assert_eq!(decidable_start(&arc, true, 25, 200, 0), Some(200));
        assert_eq!(decidable_start(&arc, true, 25, 200, 399), Some(200));
        // D is the curved rule's first step from the walk's start, before any window.
        assert_eq!(line_start(&arc, 25), decidable_start(&arc, true, 25, 0, 0));
        // Counting from a later start waits for the chord from there.
        let later = first_curved(&smooth(&arc, 25), 150, 400).unwrap();
        assert!((later as f64 - 150.0 - steps).abs() <= 2.0, "{later}");
    }

    #[test]
    fn gait_and_shares() {
        assert_eq!(gait_samples(0.8, 0.032), 25);
        assert_eq!(gait_samples(0.7, 0.032), 22);
        assert_eq!(gait_samples(0.01, 0.032), 1);
        assert!((share_from(&[0, 1, 1, 0], Some(1), Some(1)) - 2.0 / 3.0).abs() < 1e-12);
        assert!(share_from(&[0, 1], Some(1), None).is_nan());
        assert!(share_from(&[0, 1], Some(1), Some(2)).is_nan());
        assert_eq!(share_from(&[0, 1], None, Some(0)), 0.0);
    }
}
