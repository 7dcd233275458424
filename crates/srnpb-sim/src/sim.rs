//! One walk: build the walker, let it settle, walk the path with the gait and the steering,
//! record the torso until it passes the path's end.

use crate::record::{Recorder, Stamp, gaussian};
use crate::steer::Steering;
use crate::walker::{GaitCommand, HIP_HEIGHT, SWAY_PER_RAD, TorsoPose, Walker, wrap};
use crate::{Error, Metadata, PathSpec, Result, Trajectory, VERSION, WalkerOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use srnpb_core::Cancel;

/// Standing time before the walk (and the recording) starts, seconds: the robot is built with
/// its feet just touching the floor and needs a moment to sag onto its motors.
pub const SETTLE_TIME: f64 = 0.5;
/// Spacing of the steering's reference polyline, metres.
const POLYLINE_SPACING: f64 = 0.005;
/// Torso lower than this (centre above the floor, metres) counts as a fall.
const MIN_HEIGHT: f64 = 0.5 * HIP_HEIGHT;
/// Torso tilted further than this from upright (cosine of the tilt) counts as tipped over.
const MIN_UP_Z: f64 = 0.707; // 45 degrees
/// Farther than this from the path, metres, the walk has failed.
const MAX_OFF_PATH: f64 = 0.25;
/// Slowest plausible speed as a fraction of the nominal one, for the time limit.
const SLOWEST: f64 = 0.3;
/// Distance per gait cycle at full stride, metres (measured: 0.8 s cycles walk 0.105 m/s).
const CYCLE_DISTANCE: f64 = 0.084;

/// Walk `path` with the rapier walker and record the torso's ground-plane trajectory.
pub fn simulate(path: &PathSpec, opts: &WalkerOptions) -> Result<Trajectory> {
    simulate_with(path, opts, &Cancel::NEVER)
}

/// [`simulate`] that stops with [`Error::Cancelled`] when `cancel` asks (checked every
/// physics step).
pub fn simulate_with(path: &PathSpec, opts: &WalkerOptions, cancel: &Cancel) -> Result<Trajectory> {
    path.validate()?;
    opts.validate()?;
    let mut traj = walk_with(path, opts, cancel, &mut |_, _| {})?;
    traj.meta = Metadata {
        path: Some(path.clone()),
        preset: None,
        options: Some(opts.clone()),
        version: VERSION.to_string(),
        source: Some("srnpb-sim rapier hexapod".to_string()),
        untimed: false,
        ..Metadata::default()
    };
    Ok(traj)
}

/// [`simulate`] on the named preset (see [`crate::PRESETS`]).
pub fn simulate_preset(name: &str, opts: &WalkerOptions) -> Result<Trajectory> {
    let path = PathSpec::preset(name)?;
    let mut traj = simulate(&path, opts)?;
    traj.meta.preset = Some(name.to_string());
    Ok(traj)
}

/// The walk, with `disturb(walker, t)` called before every physics step (tests push the robot).
fn walk_with(
    path: &PathSpec,
    opts: &WalkerOptions,
    cancel: &Cancel,
    disturb: &mut dyn FnMut(&mut Walker, f64),
) -> Result<Trajectory> {
    let (mut walker, mut sup) = start(path, opts);
    let mut n: u64 = 0;
    loop {
        if cancel.requested() {
            return Err(Error::Cancelled);
        }
        let t = n as f64 * sup.dt;
        let Some(cmd) = sup.tick(walker.torso(), t)? else {
            break;
        };
        walker.drive(&cmd);
        disturb(&mut walker, t);
        walker.step();
        n += 1;
    }
    Ok(sup.into_trajectory())
}

/// Build the walker at its (noisy) start pose, let it settle, and set up the supervisor.
fn start(path: &PathSpec, opts: &WalkerOptions) -> (Walker, Supervisor) {
    let dt = 1.0 / opts.physics_hz;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let (nx, ny, nyaw) = if opts.noise > 0.0 {
        (
            opts.noise * gaussian(&mut rng),
            opts.noise * gaussian(&mut rng),
            10.0 * opts.noise * gaussian(&mut rng),
        )
    } else {
        (0.0, 0.0, 0.0)
    };

    let mut walker = Walker::new(0.0, 0.0, path.start_heading() + nyaw, opts.physics_hz);
    let settle_steps = (SETTLE_TIME / dt).round() as u64;
    let stand = GaitCommand {
        phase: 0.0,
        stride_left: 0.0,
        stride_right: 0.0,
        roll: 0.0,
    };
    for _ in 0..settle_steps {
        walker.drive(&stand);
        walker.step();
    }
    // The recording frame puts the settled torso at the (noisy) start pose, so the walk starts
    // at (0, 0) up to the start noise; the floor is uniform, so this is a pure relabelling.
    let settled = walker.torso();
    let nominal_speed = CYCLE_DISTANCE / opts.period;
    let max_time = path.arc_length() / (SLOWEST * nominal_speed) + 2.0 * opts.period;
    let capacity = (max_time / opts.sample) as usize + 2;
    let sup = Supervisor {
        dt,
        period: opts.period,
        roll_amp: opts.sway / SWAY_PER_RAD,
        max_time,
        origin: (settled.x - nx, settled.y - ny),
        heading: settled.heading,
        last_raw: settled.heading,
        steering: Steering::new(path.points(POLYLINE_SPACING)),
        rec: Recorder::new(opts.sample, opts.noise, rng, capacity.min(1 << 20)),
    };
    (walker, sup)
}

/// Everything a walk does per physics step apart from the physics: fall checks, steering,
/// recording and the gait command. Allocates nothing per step (tested).
struct Supervisor {
    dt: f64,
    period: f64,
    /// Leg roll amplitude for the requested sway, radians.
    roll_amp: f64,
    max_time: f64,
    /// World position of the recording frame's origin.
    origin: (f64, f64),
    /// Unwrapped heading and the last raw one it was unwrapped from.
    heading: f64,
    last_raw: f64,
    steering: Steering,
    rec: Recorder,
}

impl Supervisor {
    /// Look at the torso at time `t`: the gait command for the next step, `None` once the path's
    /// end is passed, or the fall.
    fn tick(&mut self, pose: TorsoPose, t: f64) -> Result<Option<GaitCommand>> {
        self.heading += wrap(pose.heading - self.last_raw);
        self.last_raw = pose.heading;
        let heading = self.heading;
        let (x, y) = (pose.x - self.origin.0, pose.y - self.origin.1);
        let fell = |reason: String| Error::Fell {
            time: t,
            x,
            y,
            reason,
        };
        if pose.z < MIN_HEIGHT {
            return Err(fell(format!(
                "torso too low ({:.3} m above the floor)",
                pose.z
            )));
        }
        if pose.up_z < MIN_UP_Z {
            let tilt = pose.up_z.clamp(-1.0, 1.0).acos().to_degrees();
            return Err(fell(format!(
                "tipped over ({tilt:.0} degrees from upright)"
            )));
        }
        let steer = self.steering.update(x, y, heading, self.dt);
        if steer.off_path > MAX_OFF_PATH {
            return Err(fell(format!(
                "strayed {:.3} m from the path",
                steer.off_path
            )));
        }
        self.rec.push(Stamp { t, x, y, heading });
        if steer.done {
            return Ok(None);
        }
        if t > self.max_time {
            return Err(fell(format!(
                "did not reach the path's end within {:.1} s (stuck)",
                self.max_time
            )));
        }
        let phase = t / self.period;
        // Ramp the stride up over the first cycle so the first step is not a jolt.
        let ramp = phase.min(1.0);
        Ok(Some(GaitCommand {
            phase,
            stride_left: ramp * (1.0 - steer.turn),
            stride_right: ramp * (1.0 + steer.turn),
            roll: ramp * self.roll_amp * (std::f64::consts::TAU * phase).sin(),
        }))
    }

    fn into_trajectory(self) -> Trajectory {
        Trajectory {
            t: self.rec.t,
            x: self.rec.x,
            y: self.rec.y,
            heading: self.rec.heading,
            meta: Metadata::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Walk `line` (up the y axis) with a rolling torque on the torso from 2 s to 2.3 s.
    fn shoved(torque: f32) -> Result<Trajectory> {
        let opts = WalkerOptions::default();
        let path = PathSpec::preset("line").unwrap();
        walk_with(&path, &opts, &Cancel::NEVER, &mut |w, t| {
            let on = (2.0..2.3).contains(&t);
            w.shove([0.0; 3], [0.0, if on { torque } else { 0.0 }, 0.0]);
        })
    }

    #[test]
    fn a_fall_ends_the_walk_saying_when_and_where() {
        // The walker is about 0.2 m up the line at 2 s.
        match shoved(3.0) {
            Err(Error::Fell { time, x, y, reason }) => {
                println!("fell at {time} s at ({x}, {y}): {reason}");
                assert!((2.0..3.5).contains(&time), "{time}");
                assert!(x.abs() < 0.3 && (0.1..0.5).contains(&y), "({x}, {y})");
                assert!(
                    reason.contains("tipped") || reason.contains("too low"),
                    "{reason}"
                );
            }
            Err(e) => panic!("not a fall: {e}"),
            Ok(_) => panic!("a 3 N m twist did not topple the walker"),
        }
        // A gentle push only wobbles it: it still arrives.
        assert!(shoved(0.1).is_ok());
    }

    /// Counts this thread's allocations, so parallel tests do not disturb the count.
    struct Counting;
    thread_local! {
        static ALLOCS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    }
    unsafe impl std::alloc::GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
            let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
            // SAFETY: forwarded unchanged to the system allocator.
            unsafe { std::alloc::System.alloc(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
            // SAFETY: forwarded unchanged to the system allocator.
            unsafe { std::alloc::System.dealloc(ptr, layout) }
        }
    }
    #[global_allocator]
    static COUNTING: Counting = Counting;

    #[test]
    fn the_per_step_logic_allocates_nothing() {
        let (opts, path) = (
            WalkerOptions::default(),
            PathSpec::preset("circle").unwrap(),
        );
        let (mut walker, mut sup) = start(&path, &opts);
        let mut ours = 0;
        for n in 0..600 {
            let t = n as f64 * sup.dt;
            let before = ALLOCS.with(|c| c.get());
            let pose = walker.torso();
            let cmd = sup.tick(pose, t).unwrap().unwrap();
            walker.drive(&cmd);
            ours += ALLOCS.with(|c| c.get()) - before;
            // rapier's step allocates (about 23 times a step); only ours is counted.
            walker.step();
        }
        assert_eq!(ours, 0);
        assert!(sup.rec.t.len() > 300);
    }
}
