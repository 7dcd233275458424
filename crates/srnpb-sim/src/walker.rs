//! The rapier hexapod: a free torso with six legs as one multibody, driven only by joint
//! motors following a tripod gait. Multibody joints, because the same robot made of impulse
//! joints drifts and falls (see shared/design/walker.md).

use rapier3d::prelude::*;
use std::f64::consts::{PI, TAU};

/// Torso half extents, metres (0.24 x 0.12 x 0.04 m box).
const TORSO_HALF: [f32; 3] = [0.12, 0.06, 0.02];
/// Torso mass, kg.
const TORSO_MASS: f32 = 0.46;
/// Height of the hips (torso centre) above the floor when standing, metres.
pub(crate) const HIP_HEIGHT: f64 = 0.10;
/// Hip positions along the torso, metres from its centre (front, middle, back).
const HIP_X: [f32; 3] = [0.10, 0.0, -0.10];
/// Foot centre relative to the lift joint in the leg's frame: sideways reach and drop, metres.
const FOOT_REACH: f32 = 0.11;
const FOOT_RADIUS: f32 = 0.015;
const FOOT_DROP: f32 = HIP_HEIGHT as f32 - FOOT_RADIUS;
const FOOT_MASS: f32 = 0.03;
const COXA_MASS: f32 = 0.01;
const FRICTION: f32 = 1.0;
/// Motor stiffness and damping: >= 1e4 holds the targets (1e3 leaves a steady error).
const STIFFNESS: f32 = 1.0e4;
const DAMPING: f32 = 200.0;
/// Half the fore-aft sweep of a leg at full stride, radians.
pub(crate) const STRIDE: f64 = 0.21;
/// Foot lift of a swinging leg, radians, on top of the sway roll so feet still clear the floor.
const LIFT: f64 = 0.35;
/// Half the distance between the left and right feet, metres: the lever of differential
/// steering.
pub(crate) const HALF_TRACK: f64 = TORSO_HALF[1] as f64 + FOOT_REACH as f64;
/// Peak lateral torso shift per radian of leg roll amplitude, metres, measured on the `line`
/// preset (sway 0.01/0.02/0.03 m requested: 0.95/1.94/3.32 cm peak). The roll mostly tilts
/// the torso about its stance feet, so the gain is small and a 2 cm sway needs 0.54 rad.
pub(crate) const SWAY_PER_RAD: f64 = 0.037;

/// Only feet and floor collide; the robot's own parts never touch each other.
const ROBOT: Group = Group::GROUP_1;
const FLOOR: Group = Group::GROUP_2;

/// One leg: a yaw joint (about z, swings the foot fore and aft) on a coxa body, then a lift
/// joint (about x) carrying the foot.
struct Leg {
    yaw: MultibodyJointHandle,
    lift: MultibodyJointHandle,
    /// +1 for a left leg (y > 0), -1 for a right leg.
    side: f64,
    /// Gait phase offset: the two tripods are half a cycle apart.
    offset: f64,
}

/// Where the torso is.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TorsoPose {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    /// Heading of the torso's forward axis in the floor plane, radians in (-pi, pi].
    pub heading: f64,
    /// z component of the torso's up axis: 1 upright, 0 on its side.
    pub up_z: f64,
}

/// What the gait should do this step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GaitCommand {
    /// Gait phase in cycles (any real; only the fraction matters).
    pub phase: f64,
    /// Stride of the left and right legs as a fraction of [`STRIDE`].
    pub stride_left: f64,
    pub stride_right: f64,
    /// Roll of all legs, radians (the lateral sway).
    pub roll: f64,
}

/// The robot in its world.
pub(crate) struct Walker {
    world: PhysicsWorld,
    torso: RigidBodyHandle,
    legs: Vec<Leg>,
}

fn v3(x: f32, y: f32, z: f32) -> Vector {
    Vector::new(x, y, z)
}

impl Walker {
    /// Build the robot standing with its torso centre above (x, y), facing `heading`.
    pub(crate) fn new(x: f64, y: f64, heading: f64, physics_hz: f64) -> Walker {
        let mut world = PhysicsWorld {
            gravity: v3(0.0, 0.0, -9.81),
            ..PhysicsWorld::default()
        };
        let ip = &mut world.integration_parameters;
        ip.dt = (1.0 / physics_hz) as f32;
        ip.length_unit = 0.1;
        // The multibody mass matrix is rebuilt at every solver substep and dominates the cost
        // (65 % at 4 substeps), so one substep with two PGS passes: 3.2x faster, and the walks
        // stay as accurate (measured on every preset).
        ip.num_solver_iterations = 1;
        ip.num_internal_pgs_iterations = 2;

        let robot_groups = InteractionGroups::new(ROBOT, FLOOR, InteractionTestMode::And);
        let floor_groups = InteractionGroups::new(FLOOR, ROBOT, InteractionTestMode::And);
        let no_contact = InteractionGroups::new(Group::NONE, Group::NONE, InteractionTestMode::And);

        let floor = world.insert_body(RigidBodyBuilder::fixed().translation(v3(0.0, 0.0, -0.1)));
        world.insert_collider(
            ColliderBuilder::cuboid(200.0, 200.0, 0.1)
                .friction(FRICTION)
                .collision_groups(floor_groups),
            Some(floor),
        );

        let rot = Rotation::from_rotation_z(heading as f32);
        let base = v3(x as f32, y as f32, HIP_HEIGHT as f32);
        let place = |local: Vector| base + rot * local;
        let body = |at: Vector| {
            RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(at, rot))
                .can_sleep(false)
        };

        let torso = world.insert_body(body(base));
        let [hx, hy, hz] = TORSO_HALF;
        world.insert_collider(
            ColliderBuilder::cuboid(hx, hy, hz)
                .mass(TORSO_MASS)
                .collision_groups(no_contact),
            Some(torso),
        );

        let mut legs = Vec::with_capacity(6);
        for (i, &hip_x) in HIP_X.iter().enumerate() {
            for side in [1.0_f32, -1.0] {
                let hip = v3(hip_x, side * hy, 0.0);
                let coxa = world.insert_body(body(place(hip)));
                world.insert_collider(
                    ColliderBuilder::ball(0.01)
                        .mass(COXA_MASS)
                        .collision_groups(no_contact),
                    Some(coxa),
                );
                let foot = world.insert_body(body(place(hip)));
                world.insert_collider(
                    ColliderBuilder::ball(FOOT_RADIUS)
                        .translation(v3(0.0, side * FOOT_REACH, -FOOT_DROP))
                        .mass(FOOT_MASS)
                        .friction(FRICTION)
                        .collision_groups(robot_groups),
                    Some(foot),
                );
                let yaw_joint = RevoluteJointBuilder::new(Vector::Z)
                    .local_anchor1(hip)
                    .local_anchor2(Vector::ZERO)
                    .motor_position(0.0, STIFFNESS, DAMPING)
                    .contacts_enabled(false);
                let lift_joint = RevoluteJointBuilder::new(Vector::X)
                    .local_anchor1(Vector::ZERO)
                    .local_anchor2(Vector::ZERO)
                    .motor_position(0.0, STIFFNESS, DAMPING)
                    .contacts_enabled(false);
                // Inserting into a fresh tree cannot form a cycle, so these never fail.
                let yaw = world
                    .insert_multibody_joint(torso, coxa, yaw_joint)
                    .expect("a fresh leg cannot close a kinematic loop");
                let lift = world
                    .insert_multibody_joint(coxa, foot, lift_joint)
                    .expect("a fresh leg cannot close a kinematic loop");
                // Tripods: front-left, middle-right, back-left against the others.
                let left = side > 0.0;
                let tripod_a = (i % 2 == 0) == left;
                legs.push(Leg {
                    yaw,
                    lift,
                    side: f64::from(side),
                    offset: if tripod_a { 0.0 } else { 0.5 },
                });
            }
        }
        Walker { world, torso, legs }
    }

    /// Set every motor target for this step.
    pub(crate) fn drive(&mut self, cmd: &GaitCommand) {
        for leg in &self.legs {
            let u = (cmd.phase + leg.offset).rem_euclid(1.0);
            let stride = if leg.side > 0.0 {
                cmd.stride_left
            } else {
                cmd.stride_right
            } * STRIDE;
            // Stance (first half): the foot sweeps back linearly, pushing the torso forward;
            // swing: it returns forward along a cosine, lifted along a half sine.
            let (fore, lift) = if u < 0.5 {
                (stride * (1.0 - 4.0 * u), 0.0)
            } else {
                let v = 2.0 * u - 1.0;
                (
                    -stride * (PI * v).cos(),
                    (LIFT + cmd.roll.abs()) * (PI * v).sin(),
                )
            };
            // A left foot moves forward under negative yaw, a right one under positive.
            let yaw = -leg.side * fore;
            let lift = leg.side * lift + cmd.roll;
            set_target(&mut self.world.multibody_joints, leg.yaw, yaw);
            set_target(&mut self.world.multibody_joints, leg.lift, lift);
        }
    }

    /// Advance the physics by one step.
    pub(crate) fn step(&mut self) {
        self.world.step();
    }

    /// Push and twist the torso (N, N m, world axes) until changed, to test fall detection.
    /// (An impulse would be lost: the multibody solver owns its links' velocities.)
    #[cfg(test)]
    pub(crate) fn shove(&mut self, force: [f32; 3], torque: [f32; 3]) {
        let torso = &mut self.world.bodies[self.torso];
        torso.reset_forces(true);
        torso.reset_torques(true);
        torso.add_force(v3(force[0], force[1], force[2]), true);
        torso.add_torque(v3(torque[0], torque[1], torque[2]), true);
    }

    /// The torso's pose.
    pub(crate) fn torso(&self) -> TorsoPose {
        let body = &self.world.bodies[self.torso];
        let p = body.translation();
        let r = *body.rotation();
        let fwd = r * Vector::X;
        let up = r * Vector::Z;
        TorsoPose {
            x: f64::from(p.x),
            y: f64::from(p.y),
            z: f64::from(p.z),
            heading: f64::from(fwd.y).atan2(f64::from(fwd.x)),
            up_z: f64::from(up.z),
        }
    }
}

fn set_target(joints: &mut MultibodyJointSet, handle: MultibodyJointHandle, target: f64) {
    if let Some((mb, link)) = joints.get_mut(handle)
        && let Some(link) = mb.link_mut(link)
    {
        link.joint
            .data
            .set_motor_position(JointAxis::AngX, target as f32, STIFFNESS, DAMPING);
    }
}

/// Wrap an angle difference into (-pi, pi].
pub(crate) fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w == -PI { PI } else { w }
}
