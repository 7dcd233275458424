//! Pure-pursuit steering along the reference polyline, and the path's end.

use crate::walker::{HALF_TRACK, wrap};

/// Look-ahead distance along the path, metres.
const LOOKAHEAD: f64 = 0.12;
/// How far ahead of the last nearest point to search for the next one, metres: a short window
/// keeps the tracker from jumping to a later part of a path that comes back near itself.
const SEARCH_AHEAD: f64 = 0.25;
/// Differential stride per unit of curvature error is scaled by this to cover foot slip.
const SLIP: f64 = 1.5;
/// Time constant of the turn command's low-pass, seconds: smooths the gait's own wobble out
/// of the steering.
const TURN_TAU: f64 = 0.25;

/// What the steering decided this step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Steer {
    /// Turn command in [-1, 1]: positive turns left (shorter left strides).
    pub turn: f64,
    /// Distance from the torso to the path, metres.
    pub off_path: f64,
    /// The torso has passed the path's end.
    pub done: bool,
}

/// Follows a polyline by pure pursuit.
pub(crate) struct Steering {
    pts: Vec<[f64; 2]>,
    /// Arc length at each point.
    arc: Vec<f64>,
    /// Segment of the last nearest point.
    seg: usize,
    turn: f64,
}

impl Steering {
    /// `pts`: at least two points of the reference path.
    pub(crate) fn new(pts: Vec<[f64; 2]>) -> Steering {
        let mut arc = Vec::with_capacity(pts.len());
        let mut s = 0.0;
        for (i, p) in pts.iter().enumerate() {
            if i > 0 {
                s += (p[0] - pts[i - 1][0]).hypot(p[1] - pts[i - 1][1]);
            }
            arc.push(s);
        }
        Steering {
            pts,
            arc,
            seg: 0,
            turn: 0.0,
        }
    }

    /// Point at arc length `s`, extended past the end along the last segment.
    fn at(&self, s: f64) -> [f64; 2] {
        let n = self.pts.len();
        let i = match self.arc.binary_search_by(|a| a.total_cmp(&s)) {
            Ok(i) => i.min(n - 2),
            Err(i) => i.clamp(1, n - 1) - 1,
        };
        let (a, b) = (self.pts[i], self.pts[i + 1]);
        let len = (self.arc[i + 1] - self.arc[i]).max(1e-12);
        let f = (s - self.arc[i]) / len;
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }

    /// Update from the torso's position and heading; `dt` seconds since the last call.
    pub(crate) fn update(&mut self, x: f64, y: f64, heading: f64, dt: f64) -> Steer {
        let n = self.pts.len();
        // Nearest point on the segments within the search window.
        let (mut best_d2, mut best_seg, mut best_f) = (f64::MAX, self.seg, 0.0);
        let limit = self.arc[self.seg] + SEARCH_AHEAD;
        let mut i = self.seg;
        while i + 1 < n && self.arc[i] <= limit {
            let (a, b) = (self.pts[i], self.pts[i + 1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = (dx * dx + dy * dy).max(1e-24);
            let f = (((x - a[0]) * dx + (y - a[1]) * dy) / len2).clamp(0.0, 1.0);
            let (px, py) = (a[0] + f * dx - x, a[1] + f * dy - y);
            let d2 = px * px + py * py;
            if d2 < best_d2 {
                (best_d2, best_seg, best_f) = (d2, i, f);
            }
            i += 1;
        }
        self.seg = best_seg;
        let progress = self.arc[best_seg] + best_f * (self.arc[best_seg + 1] - self.arc[best_seg]);
        let total = self.arc[n - 1];
        // Past the end: on the far side of the line through the end point, normal to the path.
        let (end, before) = (self.pts[n - 1], self.pts[n - 2]);
        let past_end = best_seg + 2 == n
            && (x - end[0]) * (end[0] - before[0]) + (y - end[1]) * (end[1] - before[1]) >= 0.0;

        let target = self.at(progress + LOOKAHEAD);
        let (tx, ty) = (target[0] - x, target[1] - y);
        let err = wrap(ty.atan2(tx) - heading);
        let dist = tx.hypot(ty).max(1e-6);
        // Pure pursuit: curvature 2 sin(err) / distance; a differential drive turns with
        // curvature (v_r - v_l) / (2 w v) = turn / w.
        let want = (SLIP * HALF_TRACK * 2.0 * err.sin() / dist).clamp(-1.0, 1.0);
        self.turn += (want - self.turn) * (dt / TURN_TAU).min(1.0);
        Steer {
            turn: self.turn,
            off_path: best_d2.sqrt(),
            done: past_end || progress >= total,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steers_towards_the_path_and_sees_the_end() {
        let pts: Vec<[f64; 2]> = (0..=100).map(|i| [i as f64 * 0.01, 0.0]).collect();
        let mut s = Steering::new(pts);
        // Right of the line, heading along it: turn left.
        let st = s.update(0.1, -0.05, 0.0, 1.0);
        assert!(
            st.turn > 0.3 && (st.off_path - 0.05).abs() < 1e-12,
            "{st:?}"
        );
        assert!(!st.done);
        let st = s.update(0.2, 0.05, 0.0, 1.0);
        assert!(st.turn < -0.3, "{st:?}");
        let st = s.update(0.5, 0.0, 0.0, 1.0);
        assert!(st.turn.abs() < 1e-12 && !st.done);
        assert!(s.update(0.7, 0.0, 0.0, 1.0).turn.abs() < 1e-12);
        assert!(s.update(0.9, 0.0, 0.0, 1.0).turn.abs() < 1e-12);
        assert!(s.update(1.0005, 0.01, 0.0, 1.0).done);
    }
}
