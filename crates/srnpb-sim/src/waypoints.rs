//! Waypoint polylines made walkable: checked, moved to start at (0, 0), smoothed until no turn
//! is tighter than the walker's [`MIN_TURN_RADIUS`].
//!
//! The walker follows the *nearest feasible path*, not the raw polyline: features shorter than a
//! gait cycle (a recorded torso's sway, a recorder's jitter) are smoothed out with a Gaussian of
//! [`SMOOTHING`] metres along the arc, then every turn still tighter than the minimum radius is
//! relaxed locally until it is not (a square's corner becomes a fillet of about that radius).
//! Its ends stay where they were given.

use std::cell::RefCell;

use crate::paths::MIN_TURN_RADIUS;
use crate::{Error, Result};

/// Standard deviation of the Gaussian smoothing along the arc, metres: half a gait cycle's
/// distance (0.084 m at full stride), which takes a 2 cm sway down to about 1 mm
/// (tested).
pub const SMOOTHING: f64 = 0.04;
/// Spacing of the smoothed curve, metres.
const STEP: f64 = 0.01;
/// Half-chord over which curvature is measured, in steps: 5 cm, about the walker's stride.
const CHORD: usize = 5;
/// Curvature is relaxed towards this fraction of the walker's limit, so rounding leaves margin.
const MARGIN: f64 = 0.9;
/// Most relaxation passes before a path counts as infeasible.
const MAX_PASSES: usize = 20_000;
/// Two legs of a turn closer than this run back along each other, metres (twice the curve's
/// spacing).
const FOLD_WIDTH: f64 = 0.02;
/// How far a turn's legs must run back along each other for the path to be a dead end, metres.
/// Relaxation retracts such a fold from its turn only, and the passes that takes grow with about
/// the 2.6th power of how far it runs. Measured on straight, curved, zigzag, jittered, open and
/// closed folds 1 mm to 2 cm wide: every one running 0.6 m or more needed over 60,000 passes
/// (three times `MAX_PASSES`: 61,829 for a walk out 0.7 m and back, 74,666 for one along an
/// arc, 250,000 or more for 1 m); the longest that relaxed within them ran 0.25 m (9,868 passes).
/// A coil that winds in one place pairs its points as closely, but does not run away from its
/// turn (0.02 m for ten turns of 2 cm, 19,271 passes): it is no dead end.
const DEAD_END: f64 = 0.6;
/// Most steps along a fold's legs looked at: a fold running `DEAD_END` at the closest spacing
/// (half of [`STEP`]) takes 120, so what winds in one place costs a bounded look.
const FOLD_STEPS: usize = 240;
/// Most waypoints accepted (a day's walk at 1 mm spacing is far less).
pub const MAX_WAYPOINTS: usize = 1_000_000;
/// Most waypoints whose curve is kept for the next call (1.6 MB).
const KEPT: usize = 100_000;

/// What a polyline made: the curve, or the message of the error.
type Made = std::result::Result<Vec<[f64; 2]>, String>;

thread_local! {
    /// The last polyline this thread made a curve of, and what it made. A path's validation,
    /// length, start and end headings and points each ask for its curve, and relaxing a
    /// walkable hook took 0.1 s each time (five times in Python's `path_points`: 0.5 s; found
    /// by scripts/fuzz_python.py).
    static LAST: RefCell<Option<(Vec<[f64; 2]>, Made)>> = const { RefCell::new(None) };
}

#[cfg(test)]
thread_local! {
    /// Curves made (not taken from [`LAST`]) on this thread.
    static MADE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Check `points` and return the smoothed curve, about 1 cm spaced, starting at (0, 0); the
/// same polyline again (bit for bit) gets the same answer without the work.
pub(crate) fn curve(points: &[[f64; 2]]) -> Result<Vec<[f64; 2]>> {
    let same = |given: &[[f64; 2]]| {
        given.len() == points.len()
            && given
                .iter()
                .zip(points)
                .all(|(a, b)| a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits())
    };
    let kept = LAST.with_borrow(|last| match last {
        Some((given, made)) if same(given) => Some(made.clone()),
        _ => None,
    });
    let made = match kept {
        Some(made) => made,
        None => {
            #[cfg(test)]
            MADE.with(|m| m.set(m.get() + 1));
            let made = make(points);
            if points.len() <= KEPT {
                LAST.set(Some((points.to_vec(), made.clone())));
            }
            made
        }
    };
    made.map_err(Error::InvalidPath)
}

/// [`curve`], made.
fn make(points: &[[f64; 2]]) -> std::result::Result<Vec<[f64; 2]>, String> {
    let bad = |m: String| format!("waypoints: {m}");
    if points.len() < 2 {
        return Err(bad(format!("need at least 2 points, got {}", points.len())));
    }
    if points.len() > MAX_WAYPOINTS {
        return Err(bad(format!(
            "{} points, more than the {MAX_WAYPOINTS} accepted",
            points.len()
        )));
    }
    if let Some(i) = points
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(bad(format!(
            "point {i} = [{:?}, {:?}] is not finite",
            points[i][0], points[i][1]
        )));
    }
    let origin = points[0];
    let mut distinct: Vec<[f64; 2]> = vec![[0.0, 0.0]];
    for p in &points[1..] {
        let q = [p[0] - origin[0], p[1] - origin[1]];
        let last = distinct[distinct.len() - 1];
        if (q[0] - last[0]).hypot(q[1] - last[1]) > 1e-9 {
            distinct.push(q);
        }
    }
    if distinct.len() < 2 {
        return Err(bad(format!(
            "all {} points are the same position: nothing to walk",
            points.len()
        )));
    }
    let total = arc(&distinct);
    if total > crate::MAX_PATH_LENGTH {
        return Err(bad(format!(
            "path is {total:?} m long, more than the {} m accepted",
            crate::MAX_PATH_LENGTH
        )));
    }
    if total < 2.0 * STEP {
        return Err(bad(format!(
            "path is only {total:.4} m long; the walker needs at least {} m",
            2.0 * STEP
        )));
    }
    let raw = resample(&distinct, total);
    let mut smooth = gaussian(&raw);
    // No number of passes relaxes a dead end: refused at once, not after all of them.
    if let Some((i, reach)) = dead_end(&smooth) {
        return Err(bad(format!(
            "the turn at ({:.3}, {:.3}) m runs back along itself, within {FOLD_WIDTH} m, for \
             {reach:.2} m: a turn far tighter than the walker's {MIN_TURN_RADIUS} m, even \
             smoothed (waypoints that double back on themselves cannot be walked)",
            smooth[i][0] + origin[0],
            smooth[i][1] + origin[1]
        )));
    }
    relax(&mut smooth).map_err(|(i, r)| {
        bad(format!(
            "the turn at ({:.3}, {:.3}) m keeps a radius of {r:.3} m, tighter than the walker's \
             {MIN_TURN_RADIUS} m, even smoothed (waypoints that double back on themselves \
             cannot be walked)",
            smooth[i][0] + origin[0],
            smooth[i][1] + origin[1]
        ))
    })?;
    Ok(smooth)
}

/// Length of a polyline.
pub(crate) fn arc(pts: &[[f64; 2]]) -> f64 {
    pts.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

/// Points `total / ceil(total / STEP)` apart along the polyline, both ends included.
fn resample(pts: &[[f64; 2]], total: f64) -> Vec<[f64; 2]> {
    let n = (total / STEP).ceil().max(1.0) as usize;
    let gap = total / n as f64;
    let mut out = Vec::with_capacity(n + 1);
    out.push(pts[0]);
    let (mut seg, mut seg_start) = (0, 0.0);
    for k in 1..n {
        let s = k as f64 * gap;
        loop {
            let len = (pts[seg + 1][0] - pts[seg][0]).hypot(pts[seg + 1][1] - pts[seg][1]);
            if s <= seg_start + len || seg + 2 == pts.len() {
                let f = ((s - seg_start) / len).clamp(0.0, 1.0);
                let (a, b) = (pts[seg], pts[seg + 1]);
                out.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
                break;
            }
            seg_start += len;
            seg += 1;
        }
    }
    out.push(pts[pts.len() - 1]);
    out
}

/// Gaussian smoothing along the (evenly spaced) points; near the ends the window shrinks
/// symmetrically, so the ends stay put.
fn gaussian(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let n = pts.len();
    let sigma = SMOOTHING / STEP;
    let reach = (3.0 * sigma).ceil() as usize;
    let weights: Vec<f64> = (0..=reach)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    (0..n)
        .map(|i| {
            let r = reach.min(i).min(n - 1 - i);
            let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
            for k in 0..=r {
                let (a, b) = (pts[i - k], pts[i + k]);
                // The centre (k = 0) is both a and b: count it once.
                let m = if k == 0 { 0.5 } else { 1.0 } * weights[k];
                sx += m * (a[0] + b[0]);
                sy += m * (a[1] + b[1]);
                sw += 2.0 * m;
            }
            [sx / sw, sy / sw]
        })
        .collect()
}

/// Radius of the circle through `a`, `b`, `c` (infinite when they are collinear).
fn radius(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let (ab, bc, ca) = (
        (b[0] - a[0]).hypot(b[1] - a[1]),
        (c[0] - b[0]).hypot(c[1] - b[1]),
        (a[0] - c[0]).hypot(a[1] - c[1]),
    );
    let cross = ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs();
    if cross < 1e-15 {
        // Collinear: straight on, or folded straight back (a hairpin, radius 0).
        let dot = (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]);
        if dot < 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        ab * bc * ca / (2.0 * cross)
    }
}

/// Radius at point `i` (not an end) over the `CHORD`-step chord around it, shorter at the ends.
fn chord_radius(pts: &[[f64; 2]], i: usize) -> f64 {
    let k = CHORD.min(i).min(pts.len() - 1 - i);
    radius(pts[i - k], pts[i], pts[i + k])
}

/// Tightest radius over `CHORD`-step chords: (index, radius).
fn tightest(pts: &[[f64; 2]]) -> (usize, f64) {
    let n = pts.len();
    let mut best = (0, f64::INFINITY);
    for i in 1..n - 1 {
        let r = chord_radius(pts, i);
        if r < best.1 {
            best = (i, r);
        }
    }
    best
}

/// The first dead end of a curve: a turn whose two legs run back along each other, within
/// [`FOLD_WIDTH`], for [`DEAD_END`] or more (pairs of points as far before and after it as each
/// other stay that close): (the turn's index, how far they run). A fold so narrow can also fool
/// the chord radius (three nearly collinear points of a reversal look like a wide circle).
fn dead_end(pts: &[[f64; 2]]) -> Option<(usize, f64)> {
    let n = pts.len();
    let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    (1..n - 1).find_map(|i| {
        let mut reach = 0.0f64;
        for k in (1..=FOLD_STEPS.min(i).min(n - 1 - i))
            .take_while(|&k| dist(pts[i - k], pts[i + k]) <= FOLD_WIDTH)
        {
            reach = reach.max(dist(pts[i], pts[i - k]).min(dist(pts[i], pts[i + k])));
        }
        (reach >= DEAD_END).then_some((i, reach))
    })
}

/// Relax every point on a too-tight turn (and its chord's neighbours) towards the mean of its
/// neighbours until no radius is below the limit; the ends are fixed. Err: where and how tight.
///
/// After the first pass only the points within a chord of a moved point are measured again
/// (no other radius can have changed), so a long path with one tight corner costs that corner's
/// passes, not passes times its length.
fn relax(pts: &mut [[f64; 2]]) -> std::result::Result<(), (usize, f64)> {
    let n = pts.len();
    let limit = MIN_TURN_RADIUS / MARGIN;
    let near = |i: usize| i.saturating_sub(CHORD).max(1)..(i + CHORD + 1).min(n - 1);
    let mut tight = vec![false; n];
    let mut seen = vec![false; n];
    let (mut moved, mut check): (Vec<usize>, Vec<usize>) = (Vec::new(), (1..n - 1).collect());
    for _ in 0..MAX_PASSES {
        let mut any = false;
        moved.iter().for_each(|&i| tight[i] = false);
        moved.clear();
        for &i in &check {
            if chord_radius(pts, i) < limit {
                any = true;
                for j in near(i) {
                    if !tight[j] {
                        tight[j] = true;
                        moved.push(j);
                    }
                }
            }
        }
        if !any {
            return Ok(());
        }
        // In index order, as a sweep over the whole path moves them.
        moved.sort_unstable();
        for &i in &moved {
            let (a, b) = (pts[i - 1], pts[i + 1]);
            pts[i] = [
                0.5 * pts[i][0] + 0.25 * (a[0] + b[0]),
                0.5 * pts[i][1] + 0.25 * (a[1] + b[1]),
            ];
        }
        check.clear();
        for &i in &moved {
            for j in near(i) {
                if !seen[j] {
                    seen[j] = true;
                    check.push(j);
                }
            }
        }
        check.iter().for_each(|&j| seen[j] = false);
    }
    let (i, r) = tightest(pts);
    if r < MIN_TURN_RADIUS {
        Err((i, r))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_polyline_that_doubles_back_is_refused_and_a_sharp_hook_is_relaxed() {
        // Found by the fuzzer: the hook took over a second when every pass measured the whole
        // path; measuring only around the moved points, it relaxes into a walkable curve.
        let hook = curve(&[[0.0, 0.0], [0.5, 0.95], [0.0, 0.6]]).unwrap();
        let (_, r) = tightest(&hook);
        assert!(r >= MIN_TURN_RADIUS, "{r}");
        // Doubling back within a millimetre cannot be walked: a dead end, refused at once.
        let e = curve(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.001]]).unwrap_err();
        assert!(e.to_string().contains("tighter than the walker"), "{e}");
    }

    /// The curve `curve` relaxes, of points starting at (0, 0).
    fn smoothed(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
        gaussian(&resample(points, arc(points)))
    }

    #[test]
    fn dead_ends_are_refused_at_once_and_folds_that_relax_are_not() {
        // Out 1 m and back within 1 mm or exactly: all 20,000 passes (up to 0.45 s under load,
        // found by examples/fuzz.rs) before the same error; the fold runs back 0.96 m.
        for back in [[0.0, 0.001], [0.0, 0.0]] {
            let (_, reach) = dead_end(&smoothed(&[[0.0, 0.0], [1.0, 0.0], back])).unwrap();
            assert!((0.9..1.0).contains(&reach), "{reach}");
        }
        // Back past the start: no chord looked tight (its three points nearly collinear), so
        // it was taken as walkable and the walker strayed 0.25 m from it after 10 s.
        let e = curve(&[[0.0, 0.0], [1.0, 0.0], [-0.5, 0.001]])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("runs back along itself, within 0.02 m, for 0.9"),
            "{e}"
        );
        assert!(e.contains("tighter than the walker's"), "{e}");
        // Walked out 0.7 m and back with 3 mm of jitter (one such walk took 183,437 passes,
        // 61,829 with an exit).
        let jitter = |i: usize| 0.003 * ((i * 7919 % 13) as f64 / 6.0 - 1.0);
        let mut walk: Vec<[f64; 2]> = (0..=70).map(|i| [0.01 * i as f64, jitter(i)]).collect();
        walk.extend((0..=70).map(|i| [0.7 - 0.01 * i as f64, 0.004 + jitter(i + 71)]));
        assert!(dead_end(&smoothed(&walk)).is_some());
        // Folds that relax within the passes, however many they take, are no dead ends: a sack
        // 0.25 m deep (14,814 passes), a corridor 0.3 m long (9,868), a coil of ten 2 cm turns
        // whose points pair as closely but stay in one place (19,271).
        let coil: Vec<[f64; 2]> = (0..=400)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 40.0;
                [0.02 * a.sin(), 0.02 - 0.02 * a.cos()]
            })
            .chain([[0.5, 0.0]])
            .collect();
        let sack = [[0.0, 0.0], [0.25, 0.0], [0.0, 0.001]];
        let corridor = [[-0.5, 0.0], [0.3, 0.0], [0.0, 0.002], [0.0, 1.0]];
        for walkable in [&coil[..], &sack, &corridor] {
            assert_eq!(dead_end(&smoothed(walkable)), None);
            assert!(curve(walkable).is_ok());
        }
    }

    #[test]
    fn a_path_asked_for_its_curve_again_and_again_relaxes_it_once() {
        // Found by scripts/fuzz_python.py: srnpb.simulate of the hook took over 1 s, most of
        // it the same relaxation made again for each of the path's uses.
        let made = || MADE.with(|m| m.get());
        let hook = vec![[0.0, 0.0], [0.5, 0.95], [0.0, 0.6]];
        let fresh = make(&hook).unwrap();
        let spec = crate::PathSpec::Waypoints {
            points: hook.clone(),
        };
        let before = made();
        spec.check_given().unwrap();
        let _ = (spec.arc_length(), spec.start_heading(), spec.points(0.01));
        assert_eq!(made() - before, 1);
        assert_eq!(curve(&hook).unwrap(), fresh);
        // Another polyline is another curve, and so is the same one with a -0.0 for a 0.0.
        let mut turned = hook.clone();
        turned[0][0] = -0.0;
        assert!(curve(&turned).is_ok());
        assert!(curve(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]).is_err());
        assert!(curve(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]).is_err());
        assert_eq!(made() - before, 3);
    }

    #[test]
    fn a_straight_polyline_stays_straight_and_ends_stay_put() {
        let c = curve(&[[1.0, 2.0], [1.5, 2.0], [2.0, 2.0]]).unwrap();
        assert_eq!(c[0], [0.0, 0.0]);
        assert!((c[c.len() - 1][0] - 1.0).abs() < 1e-12, "{:?}", c.last());
        assert!(c.iter().all(|p| p[1].abs() < 1e-12));
        assert!((arc(&c) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_corner_is_rounded_to_the_walkers_radius() {
        let c = curve(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).unwrap();
        let (_, r) = tightest(&c);
        assert!(r >= MIN_TURN_RADIUS, "{r}");
        // A fillet of radius R cuts a right-angle corner by R (sqrt 2 - 1) = 0.10 m for 0.25 m.
        let cut = c
            .iter()
            .map(|p| (p[0] - 1.0).hypot(p[1]))
            .fold(f64::INFINITY, f64::min);
        assert!((0.05..0.2).contains(&cut), "{cut}");
        let end = c[c.len() - 1];
        assert!((end[0] - 1.0).abs() < 1e-12 && (end[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn sway_is_smoothed_away() {
        let pts: Vec<[f64; 2]> = (0..=300)
            .map(|i| {
                let x = i as f64 * 0.004;
                [x, 0.02 * (std::f64::consts::TAU * x / 0.084).sin()]
            })
            .collect();
        let c = curve(&pts).unwrap();
        let mid = &c[15..c.len() - 15];
        let wobble = mid.iter().map(|p| p[1].abs()).fold(0.0, f64::max);
        assert!(wobble < 0.0015, "{wobble}");
    }

    #[test]
    fn bad_waypoints_are_refused_by_name() {
        let err = |p: &[[f64; 2]]| curve(p).unwrap_err().to_string();
        let e = err(&[[0.0, 0.0]]);
        assert!(e.contains("at least 2 points, got 1"), "{e}");
        let e = err(&[]);
        assert!(e.contains("got 0"), "{e}");
        let e = err(&[[0.0, 0.0], [f64::NAN, 1.0]]);
        assert!(e.contains("point 1 = [NaN, 1.0] is not finite"), "{e}");
        let e = err(&[[0.5, 0.5], [0.5, 0.5], [0.5, 0.5]]);
        assert!(e.contains("all 3 points are the same"), "{e}");
        let e = err(&[[0.0, 0.0], [0.005, 0.0]]);
        assert!(e.contains("only 0.0050 m long"), "{e}");
        let e = err(&[[0.0, 0.0], [1e3, 0.0]]);
        assert!(e.contains("more than the 100 m"), "{e}");
        // Out and straight back: a hairpin no smoothing makes walkable.
        let e = err(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]);
        assert!(e.contains("tighter than the walker's"), "{e}");
    }
}
