//! [`HouseholdWorld`]: seeded placements at a location, the robot's 10 Hz step (base, hip,
//! gripper), its sensors (wheel odometry, hip encoder, finger gap and forces, the palm's
//! proximity ray, the rig's pose on the tilting neck) and the truth for evaluation.

use afford_core::scene::{Appearance, Scene, SceneObject, Shape};
use afford_core::CoreError;
use parry3d_f64::glamx::glam::{DQuat, EulerRot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;

use super::calibration::*;
use crate::rapier::RapierSets;
use crate::tabletop::physics::{f32pose, object_colliders};
use crate::SimError;

/// Where the target stands: one of [`LOCATIONS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// The table top, 0.75 m.
    Table,
    /// The fridge shelf, 1.30 m.
    Fridge,
    /// The floor.
    Floor,
}

impl Location {
    /// Looks a location up by name.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming `location` for a name not in [`LOCATIONS`].
    pub fn by_name(name: &str) -> Result<Self, CoreError> {
        match name {
            "table" => Ok(Location::Table),
            "fridge" => Ok(Location::Fridge),
            "floor" => Ok(Location::Floor),
            _ => Err(CoreError::invalid(
                "location",
                format!("{name:?}"),
                format!("expected one of {}", LOCATIONS.join(", ")),
            )),
        }
    }

    /// Its index in [`LOCATIONS`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        LOCATIONS[self.index()]
    }
}

/// The gripper's command, kept until the next one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GripperCommand {
    /// Drive both fingers outward with the finger force.
    Open,
    /// Drive both fingers inward with the finger force: they stop on what they touch.
    Close,
}

impl GripperCommand {
    /// `"open"` or `"close"`.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming `gripper` for anything else.
    pub fn by_name(name: &str) -> Result<Self, CoreError> {
        match name {
            "open" => Ok(GripperCommand::Open),
            "close" => Ok(GripperCommand::Close),
            _ => Err(CoreError::invalid("gripper", format!("{name:?}"), "expected \"open\" or \"close\"")),
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            GripperCommand::Open => "open",
            GripperCommand::Close => "close",
        }
    }
}

/// What the world is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct HouseholdConfig {
    /// Seed of the placements and the robot's start (ChaCha8).
    pub seed: u64,
    /// Where the target stands.
    pub location: Location,
    /// Index of the target in [`objects`].
    pub target: usize,
    /// Other objects of the set placed beside the target, at most [`MAX_CLUTTER`].
    pub clutter: usize,
}

/// What the robot senses after a step: its own sensors only, no truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Simulated time since the world was handed over (s).
    pub time_s: f64,
    /// Wheel odometry `(x, y, yaw)` (m, m, rad) in the frame of the robot's start pose.
    pub odometry: [f64; 3],
    /// Forward distance the encoders integrated since the start (m): eq. 5.7's `S_forward`.
    pub odometry_forward_m: f64,
    /// The hip encoder's angle (rad, positive raises the arm).
    pub hip_rad: f64,
    /// The hip servo's setpoint (rad): the integrated rate commands, within the limits.
    pub hip_setpoint_rad: f64,
    /// The neck's tilt (rad, positive looks up).
    pub neck_tilt_rad: f64,
    /// Gap between the fingers' inner faces (m).
    pub finger_gap_m: f64,
    /// Magnitude of the contact force on each finger from anything not the robot's (N), the
    /// +y finger first.
    pub finger_force_n: [f64; 2],
    /// The last gripper command.
    pub gripper: GripperCommand,
    /// The gripper is commanded closed and its fingers met: it holds nothing.
    pub closed_on_nothing: bool,
    /// The proximity sensor's distance to the nearest surface ahead of the palm (m), `None`
    /// beyond its range.
    pub proximity_m: Option<f64>,
}

/// A rigid body's pose, truth (f64 copies of Rapier's f32 state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    /// The body's origin (an object's: the centre of its base; m).
    pub position_m: [f64; 3],
    /// Orientation `(x, y, z, w)`.
    pub rotation_xyzw: [f64; 4],
}

impl BodyPose {
    /// The raw bits of every field, for bit-for-bit comparisons.
    pub fn to_bits(&self) -> [u64; 7] {
        let mut bits = [0; 7];
        for (b, v) in bits.iter_mut().zip(self.position_m.iter().chain(&self.rotation_xyzw)) {
            *b = v.to_bits();
        }
        bits
    }
}

#[derive(Clone)]
struct Robot {
    base: RigidBodyHandle,
    arm: RigidBodyHandle,
    carriage: RigidBodyHandle,
    /// The +y finger, then the -y one.
    fingers: [RigidBodyHandle; 2],
    hip: ImpulseJointHandle,
    finger_joints: [ImpulseJointHandle; 2],
    finger_colliders: [ColliderHandle; 2],
    /// Every collider of the robot.
    colliders: Vec<ColliderHandle>,
}

/// The drive's state: the wheels' surface speeds, their angles and encoder counts, odometry.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Drive {
    /// Left, right (m/s).
    wheel_m_s: [f64; 2],
    wheel_angle_rad: [f64; 2],
    ticks: [i64; 2],
    odometry: [f64; 3],
    forward_m: f64,
}

/// The robot's collision group: it never collides with itself.
const ROBOT_GROUP: Group = Group::GROUP_2;

fn robot_groups() -> InteractionGroups {
    InteractionGroups::new(ROBOT_GROUP, Group::ALL.difference(ROBOT_GROUP), InteractionTestMode::And)
}

fn v3(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z].map(f64::from)
}

/// Planar radius of a circle about an object's (x, y) that holds it (m).
fn planar_radius_m(shape: &Shape) -> f64 {
    match shape {
        Shape::Box { size } => 0.5 * size[0].hypot(size[1]),
        Shape::Cylinder { radius, lying: false, .. } | Shape::Capsule { radius, lying: false, .. } => *radius,
        Shape::HollowCylinder { outer_radius, .. } => *outer_radius,
        Shape::Frustum { bottom_radius, top_radius, .. } => bottom_radius.max(*top_radius),
        Shape::Compound { parts } => {
            parts.iter().map(|p| p.x.hypot(p.y) + planar_radius_m(&p.shape)).fold(0.0, f64::max)
        }
        shape => shape.bounding_radius_m(),
    }
}

/// Seed 002's household world (chapter 5): furniture, the ten objects (one target at a
/// location, optional clutter beside it) and the mobile manipulator; see [`super::calibration`].
///
/// Deterministic: the same config and the same commands give bit-identical states (Rapier runs
/// single-threaded with enhanced determinism; placements from ChaCha8 seeded by the seed).
pub struct HouseholdWorld {
    config: HouseholdConfig,
    specs: Vec<ObjectSpec>,
    /// Spec index of each placed object: the target first, then the clutter.
    object_specs: Vec<usize>,
    /// The placed objects (yaw, base point) as scene objects.
    placed: Vec<SceneObject>,
    sets: RapierSets,
    pipeline: PhysicsPipeline,
    ccd: CCDSolver,
    objects: Vec<RigidBodyHandle>,
    robot: Robot,
    drive: Drive,
    start_pose: [f64; 3],
    hip_setpoint_rad: f64,
    neck_tilt_rad: f64,
    gripper: GripperCommand,
    control_steps: u64,
    steps: u64,
}

/// Body pose and colliders of an object: the body's frame is the base point turned by the
/// yaw (so that a pose reads back as a tilt of the object as placed), its pieces in it.
fn object_body(object: &SceneObject) -> (Pose, Vec<ColliderBuilder>) {
    let upright = SceneObject { x: 0.0, y: 0.0, z: 0.0, yaw: 0.0, fixed: false, ..object.clone() };
    // A single shape keeps its appearance as the compound's one part.
    let wrapped = SceneObject::new(Shape::Compound { parts: vec![upright.clone()] }, 0.0, 0.0, 0.0);
    let parts = match &object.shape {
        Shape::Compound { .. } => upright,
        _ => wrapped,
    };
    let pose = Pose::from_parts(
        Vector::new(object.x as f32, object.y as f32, object.z as f32),
        Rotation::from_rotation_z(object.yaw as f32),
    );
    (pose, object_colliders(&parts))
}

/// Volume of an object's collision pieces (m^3).
fn volume_m3(object: &SceneObject) -> f64 {
    object.parry_local_pieces().iter().map(|(_, s)| s.mass_properties(1.0).mass()).sum()
}

impl HouseholdWorld {
    /// A world built from `config`, settled for [`SETTLE_S`].
    ///
    /// # Errors
    /// An unknown target, too much clutter, or (never for the shipped calibration) no clear
    /// spot.
    pub fn new(config: HouseholdConfig) -> Result<Self, SimError> {
        let specs = objects();
        if config.target >= specs.len() {
            return Err(CoreError::invalid("target", config.target, format!("must be below {}", specs.len())).into());
        }
        if config.clutter > MAX_CLUTTER {
            return Err(CoreError::invalid("clutter", config.clutter, format!("must be at most {MAX_CLUTTER}")).into());
        }
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let (object_specs, placed) = place(&specs, &config, &mut rng)?;
        let target = &placed[0];
        let start_pose = [
            target.x - START_BACK_X_M - rng.random_range(0.0..START_EXTRA_X_M),
            target.y + rng.random_range(-START_HALF_Y_M..START_HALF_Y_M),
            rng.random_range(-START_YAW_RAD..START_YAW_RAD),
        ];

        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let ground = bodies.insert(RigidBodyBuilder::fixed());
        colliders.insert_with_parent(
            ColliderBuilder::new(SharedShape::halfspace(Vector::Z)).friction(FLOOR_FRICTION),
            ground,
            &mut bodies,
        );
        for part in furniture() {
            let body = bodies.insert(RigidBodyBuilder::fixed().pose(f32pose(part.parry_pose())));
            for collider in object_colliders(&part) {
                colliders.insert_with_parent(collider.friction(FURNITURE_FRICTION), body, &mut bodies);
            }
        }
        let objects = placed
            .iter()
            .zip(&object_specs)
            .map(|(object, &k)| {
                let spec = &specs[k];
                let density = (spec.mass_kg / volume_m3(object)) as f32;
                let (pose, pieces) = object_body(object);
                let body = bodies.insert(
                    RigidBodyBuilder::dynamic().pose(pose).angular_damping(ANGULAR_DAMPING_PER_S).can_sleep(true),
                );
                for collider in pieces {
                    colliders.insert_with_parent(
                        collider.density(density).friction(spec.friction).restitution(0.0),
                        body,
                        &mut bodies,
                    );
                }
                body
            })
            .collect();
        let mut sets = RapierSets::new(DT_S, SOLVER_ITERATIONS, bodies, colliders);
        let robot = build_robot(&mut sets, start_pose);
        let mut world = HouseholdWorld {
            config,
            specs,
            object_specs,
            placed,
            sets,
            pipeline: PhysicsPipeline::new(),
            ccd: CCDSolver::new(),
            objects,
            robot,
            drive: Drive {
                wheel_m_s: [0.0; 2],
                wheel_angle_rad: [0.0; 2],
                ticks: [0; 2],
                odometry: [0.0; 3],
                forward_m: 0.0,
            },
            start_pose,
            hip_setpoint_rad: HIP_HOME_RAD,
            neck_tilt_rad: NECK_HOME_RAD,
            gripper: GripperCommand::Open,
            control_steps: 0,
            steps: 0,
        };
        world.set_gripper_motors();
        for _ in 0..steps(SETTLE_S) {
            world.substep(0.0, 0.0, 0.0);
        }
        Ok(world)
    }

    /// The config it was built from.
    pub fn config(&self) -> &HouseholdConfig {
        &self.config
    }

    /// The object set (all ten, in [`objects`] order).
    pub fn specs(&self) -> &[ObjectSpec] {
        &self.specs
    }

    /// Spec index of each placed object: the target first, then the clutter.
    pub fn placed_specs(&self) -> &[usize] {
        &self.object_specs
    }

    /// The placed objects as placed (before settling).
    pub fn placed(&self) -> &[SceneObject] {
        &self.placed
    }

    /// Physics steps since construction (the settling included).
    pub fn steps_taken(&self) -> u64 {
        self.steps
    }

    /// Points the neck: `tilt_rad` counter-clockwise from the horizontal (a servo, exact).
    ///
    /// # Errors
    /// A non-finite tilt or one outside [`NECK_TILT_LIMITS_RAD`].
    pub fn set_neck_tilt(&mut self, tilt_rad: f64) -> Result<(), SimError> {
        let [lo, hi] = NECK_TILT_LIMITS_RAD;
        if !tilt_rad.is_finite() || !(lo..=hi).contains(&tilt_rad) {
            return Err(
                CoreError::invalid("neck_tilt_rad", tilt_rad, format!("must be finite, in [{lo}, {hi}]")).into()
            );
        }
        self.neck_tilt_rad = tilt_rad;
        Ok(())
    }

    /// One 10 Hz control step: [`SUBSTEPS`] physics steps of [`DT_S`] with the wheels driven
    /// toward `forward_m_s` and `turn_rad_s`, the hip's setpoint moving at `hip_rad_s` and the
    /// gripper driven by `gripper`; then what the robot senses.
    ///
    /// # Errors
    /// A non-finite command or one beyond [`MAX_FORWARD_M_S`], [`MAX_TURN_RAD_S`] or
    /// [`MAX_HIP_RAD_S`].
    pub fn step(
        &mut self,
        forward_m_s: f64,
        turn_rad_s: f64,
        hip_rad_s: f64,
        gripper: GripperCommand,
    ) -> Result<Observation, SimError> {
        for (name, value, max) in [
            ("forward_m_s", forward_m_s, MAX_FORWARD_M_S),
            ("turn_rad_s", turn_rad_s, MAX_TURN_RAD_S),
            ("hip_rad_s", hip_rad_s, MAX_HIP_RAD_S),
        ] {
            if !value.is_finite() || value.abs() > max {
                return Err(CoreError::invalid(name, value, format!("must be finite, within +-{max}")).into());
            }
        }
        if gripper != self.gripper {
            self.gripper = gripper;
            self.set_gripper_motors();
        }
        for _ in 0..SUBSTEPS {
            self.substep(forward_m_s, turn_rad_s, hip_rad_s);
        }
        self.control_steps += 1;
        Ok(self.observe())
    }

    fn set_gripper_motors(&mut self) {
        let velocity = match self.gripper {
            GripperCommand::Open => FINGER_SPEED_M_S,
            GripperCommand::Close => -FINGER_SPEED_M_S,
        };
        for handle in self.robot.finger_joints {
            if let Some(joint) = self.sets.impulse_joints.get_mut(handle, true) {
                joint.data.set_motor_velocity(JointAxis::LinX, velocity, FINGER_MOTOR_DAMPING_N_S_M);
            }
        }
    }

    fn robot_mass_kg() -> f64 {
        f64::from(BASE_MASS_KG + ARM_MASS_KG + CARRIAGE_MASS_KG + 2.0 * FINGER_MASS_KG)
    }

    fn substep(&mut self, forward_m_s: f64, turn_rad_s: f64, hip_rad_s: f64) {
        let dt = f64::from(DT_S);
        // The wheels' surface speeds follow the command under the motors' acceleration limit.
        let half_track = 0.5 * WHEEL_TRACK_M;
        let command = [forward_m_s - turn_rad_s * half_track, forward_m_s + turn_rad_s * half_track];
        for (w, c) in self.drive.wheel_m_s.iter_mut().zip(command) {
            *w += (c - *w).clamp(-WHEEL_ACCEL_M_S2 * dt, WHEEL_ACCEL_M_S2 * dt);
        }
        // Traction: each tyre pushes the chassis toward its own speed, up to mu m g / 2.
        let mass = Self::robot_mass_kg();
        let cap = f64::from(TRACTION_MU * GRAVITY_M_S2) * mass;
        let tau = f64::from(TRACTION_TAU_S);
        let base = &mut self.sets.bodies[self.robot.base];
        let yaw = {
            let q = base.rotation();
            f64::from(2.0 * q.z.atan2(q.w))
        };
        let (heading, left) = ([yaw.cos(), yaw.sin()], [-yaw.sin(), yaw.cos()]);
        let v = v3(base.linvel());
        let u = v[0] * heading[0] + v[1] * heading[1];
        let w = v[0] * left[0] + v[1] * left[1];
        let omega = f64::from(base.angvel().z);
        let at_wheels = [u - omega * half_track, u + omega * half_track];
        let traction: [f64; 2] = std::array::from_fn(|i| {
            (0.5 * mass * (self.drive.wheel_m_s[i] - at_wheels[i]) / tau).clamp(-0.5 * cap, 0.5 * cap)
        });
        let lateral = (-mass * w / tau).clamp(-cap, cap);
        let along = traction[0] + traction[1];
        let force = [along * heading[0] + lateral * left[0], along * heading[1] + lateral * left[1]];
        let torque = (traction[1] - traction[0]) * half_track;
        base.apply_impulse(Vector::new((force[0] * dt) as f32, (force[1] * dt) as f32, 0.0), true);
        base.apply_torque_impulse(Vector::new(0.0, 0.0, (torque * dt) as f32), true);

        let [lo, hi] = HIP_LIMITS_RAD;
        self.hip_setpoint_rad = (self.hip_setpoint_rad + hip_rad_s * dt).clamp(lo, hi);
        if let Some(joint) = self.sets.impulse_joints.get_mut(self.robot.hip, true) {
            joint.data.set_motor_position(
                JointAxis::AngX,
                self.hip_setpoint_rad as f32,
                HIP_STIFFNESS_N_M_RAD,
                HIP_DAMPING_N_M_S_RAD,
            );
        }

        self.sets.step(GRAVITY_M_S2, &mut self.pipeline, &mut self.ccd);
        self.steps += 1;

        // Encoders count the wheels' own rotation (a spinning wheel counts too); odometry
        // integrates the ticks with the nominal radius.
        let metres_per_tick = std::f64::consts::TAU * WHEEL_RADIUS_NOMINAL_M / ENCODER_TICKS_PER_REV;
        let drive = &mut self.drive;
        let moved: [f64; 2] = std::array::from_fn(|i| {
            drive.wheel_angle_rad[i] += drive.wheel_m_s[i] * dt / WHEEL_RADIUS_TRUE_M;
            let ticks = (drive.wheel_angle_rad[i] / std::f64::consts::TAU * ENCODER_TICKS_PER_REV).floor() as i64;
            let counted = (ticks - drive.ticks[i]) as f64 * metres_per_tick;
            drive.ticks[i] = ticks;
            counted
        });
        let d = 0.5 * (moved[0] + moved[1]);
        let turn = (moved[1] - moved[0]) / WHEEL_TRACK_M;
        let [x, y, th] = self.drive.odometry;
        let mid = th + 0.5 * turn;
        self.drive.odometry = [x + d * mid.cos(), y + d * mid.sin(), th + turn];
        self.drive.forward_m += d;
    }

    /// The hip encoder's angle: the arm's axis pitched against the base's (rad).
    fn hip_rad(&self) -> f64 {
        let base = self.sets.bodies[self.robot.base].rotation();
        let arm = self.sets.bodies[self.robot.arm].rotation();
        let axis = base.inverse() * (*arm * Vector::X);
        f64::from(axis.z).atan2(f64::from(axis.x))
    }

    fn finger_gap_m(&self) -> f64 {
        let carriage = self.sets.bodies[self.robot.carriage].position();
        let [a, b] = self.robot.fingers.map(|f| {
            let p = carriage.inverse_transform_point(self.sets.bodies[f].translation());
            f64::from(p.y)
        });
        a - b - 2.0 * f64::from(FINGER_HALF_M[1])
    }

    /// Net contact force on `collider` from colliders not the robot's (N) in the last step.
    fn contact_force_n(&self, collider: ColliderHandle) -> f64 {
        let mut impulse = Vector::ZERO;
        for pair in self.sets.narrow_phase.contact_pairs_with(collider) {
            let (ours_first, other) =
                if pair.collider1 == collider { (true, pair.collider2) } else { (false, pair.collider1) };
            if self.robot.colliders.contains(&other) || !pair.has_any_active_contact() {
                continue;
            }
            let j = pair.total_impulse();
            impulse += if ours_first { -j } else { j };
        }
        f64::from((impulse / DT_S).length())
    }

    /// The proximity ray's origin and direction (world).
    fn proximity_ray(&self) -> Ray {
        let carriage = self.sets.bodies[self.robot.carriage].position();
        let origin = carriage.transform_point(Vector::new(PALM_X_M + PALM_HALF_M[0], 0.0, 0.0));
        Ray::new(origin, carriage.transform_vector(Vector::X))
    }

    fn proximity_m(&self) -> Option<f64> {
        let filter = QueryFilter::new().groups(InteractionGroups::new(
            Group::ALL,
            Group::ALL.difference(ROBOT_GROUP),
            InteractionTestMode::And,
        ));
        let query = self.sets.broad_phase.as_query_pipeline(
            self.sets.narrow_phase.query_dispatcher(),
            &self.sets.bodies,
            &self.sets.colliders,
            filter,
        );
        query.cast_ray(&self.proximity_ray(), PROXIMITY_RANGE_M as f32, true).map(|(_, toi)| f64::from(toi))
    }

    /// What the robot senses now.
    pub fn observe(&self) -> Observation {
        let gap = self.finger_gap_m();
        Observation {
            time_s: self.control_steps as f64 * CONTROL_DT_S,
            odometry: self.drive.odometry,
            odometry_forward_m: self.drive.forward_m,
            hip_rad: self.hip_rad(),
            hip_setpoint_rad: self.hip_setpoint_rad,
            neck_tilt_rad: self.neck_tilt_rad,
            finger_gap_m: gap,
            finger_force_n: self.robot.finger_colliders.map(|c| self.contact_force_n(c)),
            gripper: self.gripper,
            closed_on_nothing: self.gripper == GripperCommand::Close && gap <= MIN_FINGER_GAP_M + EMPTY_GAP_TOLERANCE_M,
            proximity_m: self.proximity_m(),
        }
    }

    /// The Kinect's pose: optical centre (world, m) and world-from-camera rotation (columns:
    /// right, down, forward), from the carriage's pose, the neck offset and the neck's tilt.
    pub fn kinect_pose(&self) -> ([f64; 3], [[f64; 3]; 3]) {
        let carriage = self.sets.bodies[self.robot.carriage].position();
        let [nx, ny, nz] = NECK_FROM_TCP_M;
        let neck = carriage.transform_point(Vector::new((TCP_X_M + nx) as f32, ny as f32, nz as f32));
        let q = carriage.rotation;
        let yaw = f64::from(2.0 * q.z.atan2(q.w));
        let t = self.neck_tilt_rad;
        let forward = [t.cos() * yaw.cos(), t.cos() * yaw.sin(), t.sin()];
        let right = [yaw.sin(), -yaw.cos(), 0.0];
        let down = [
            forward[1] * right[2] - forward[2] * right[1],
            forward[2] * right[0] - forward[0] * right[2],
            forward[0] * right[1] - forward[1] * right[0],
        ];
        let rotation = std::array::from_fn(|r| [right[r], down[r], forward[r]]);
        (v3(neck), rotation)
    }

    /// Truth, for evaluation only: the base's pose `(x, y, yaw)` in the world.
    pub fn truth_base_pose(&self) -> [f64; 3] {
        let base = &self.sets.bodies[self.robot.base];
        let t = base.translation();
        let q = base.rotation();
        [f64::from(t.x), f64::from(t.y), f64::from(2.0 * q.z.atan2(q.w))]
    }

    /// Truth, for evaluation only: the robot's start pose `(x, y, yaw)`, the odometry's origin.
    pub fn truth_start_pose(&self) -> [f64; 3] {
        self.start_pose
    }

    /// Truth, for evaluation only: the tool centre point (mid-finger) in the world (m).
    pub fn truth_tcp_m(&self) -> [f64; 3] {
        let carriage = self.sets.bodies[self.robot.carriage].position();
        v3(carriage.transform_point(Vector::new(TCP_X_M as f32, 0.0, 0.0)))
    }

    /// Truth, for evaluation only: every placed object's pose (target first).
    pub fn truth_object_poses(&self) -> Vec<BodyPose> {
        self.objects
            .iter()
            .map(|&h| {
                let body = &self.sets.bodies[h];
                let (t, q) = (body.translation(), body.rotation());
                BodyPose { position_m: v3(t), rotation_xyzw: [q.x, q.y, q.z, q.w].map(f64::from) }
            })
            .collect()
    }

    /// The experimenter moves placed object `index` (0 is the target) by `(dx_m, dy_m)` across
    /// its support (seed 002's interactive grasping, fig. 5.11): the body is picked up and put
    /// down displaced, same height and orientation, at rest. A displacement into furniture or
    /// another object is resolved by the contacts of the next step (pushed out); one off the
    /// support's edge makes the object fall. Returns the displacement's length (m).
    ///
    /// # Errors
    /// An index not below the placed objects' count, a non-finite displacement or one longer
    /// than [`MAX_PUSH_M`].
    pub fn push_object(&mut self, index: usize, dx_m: f64, dy_m: f64) -> Result<f64, SimError> {
        if index >= self.objects.len() {
            return Err(CoreError::invalid("index", index, format!("must be below {}", self.objects.len())).into());
        }
        for (name, value) in [("dx_m", dx_m), ("dy_m", dy_m)] {
            if !value.is_finite() {
                return Err(CoreError::invalid(name, value, "must be finite").into());
            }
        }
        let length_m = dx_m.hypot(dy_m);
        if length_m > MAX_PUSH_M {
            return Err(CoreError::invalid(
                "dx_m, dy_m",
                format!("({dx_m}, {dy_m})"),
                format!("the displacement must be at most {MAX_PUSH_M} m long"),
            )
            .into());
        }
        let body = &mut self.sets.bodies[self.objects[index]];
        let mut pose = *body.position();
        pose.translation.x += dx_m as f32;
        pose.translation.y += dy_m as f32;
        body.set_position(pose, true);
        body.set_linvel(Vector::ZERO, true);
        body.set_angvel(Vector::ZERO, true);
        Ok(length_m)
    }

    /// Truth, for evaluation only: the placed object (index into the placed list) touching
    /// both fingers and nothing else but the robot: lifted off its support and in the hand.
    pub fn truth_held_object(&self) -> Option<usize> {
        let narrow = &self.sets.narrow_phase;
        let owner = |c: ColliderHandle| {
            self.sets.colliders.get(c).and_then(|c| c.parent()).and_then(|b| self.objects.iter().position(|&o| o == b))
        };
        let touching = |finger: ColliderHandle| -> Vec<usize> {
            narrow
                .contact_pairs_with(finger)
                .filter(|p| p.has_any_active_contact())
                .filter_map(|p| owner(if p.collider1 == finger { p.collider2 } else { p.collider1 }))
                .collect()
        };
        let [a, b] = self.robot.finger_colliders.map(touching);
        let candidate = a.into_iter().find(|i| b.contains(i))?;
        let body = &self.sets.bodies[self.objects[candidate]];
        let free = body.colliders().iter().all(|&c| {
            narrow.contact_pairs_with(c).filter(|p| p.has_any_active_contact()).all(|p| {
                let other = if p.collider1 == c { p.collider2 } else { p.collider1 };
                self.robot.colliders.contains(&other)
            })
        });
        free.then_some(candidate)
    }

    /// Evaluation: the base stands, the hip holds its setpoint and the gripper its command for
    /// `duration_s` (whole control steps); the object held at the start that stayed
    /// [`HouseholdWorld::truth_held_object`] after every step (seed 002's success: lifted and
    /// held for 2 s), else `None`.
    ///
    /// # Errors
    /// A non-finite or negative duration, or one over a minute.
    pub fn held(&mut self, duration_s: f64) -> Result<Option<usize>, SimError> {
        if !duration_s.is_finite() || !(0.0..=60.0).contains(&duration_s) {
            return Err(CoreError::invalid("duration_s", duration_s, "must be finite, in [0, 60] s").into());
        }
        let mut held = self.truth_held_object();
        for _ in 0..(duration_s / CONTROL_DT_S).round() as usize {
            self.step(0.0, 0.0, 0.0, self.gripper)?;
            if self.truth_held_object() != held {
                held = None;
            }
        }
        Ok(held)
    }

    /// The furniture, the objects where they are now (a tilted one as a compound of tilted
    /// parts) and the robot as boxes (base, column, arm, palm, fingers): an afford-core scene
    /// for the rig (resting interpenetrations not checked).
    ///
    /// # Errors
    /// Only if physics produced a non-finite pose.
    pub fn scene(&self) -> Result<Scene, SimError> {
        let mut all = furniture();
        for (object, pose) in self.placed.iter().zip(self.truth_object_poses()) {
            all.push(posed(object, &pose));
        }
        let grey = Appearance::uniform([0.25, 0.25, 0.27]);
        let dark = Appearance::uniform([0.12, 0.12, 0.12]);
        let boxed = |handle: RigidBodyHandle, local: [f32; 3], half: [f32; 3], appearance: Appearance| {
            let body = self.sets.bodies[handle].position();
            let centre = v3(body.transform_point(Vector::from(local)));
            let q = body.rotation;
            let (yaw, pitch, roll) = DQuat::from_xyzw(f64::from(q.x), f64::from(q.y), f64::from(q.z), f64::from(q.w))
                .to_euler(EulerRot::ZYX);
            let size = half.map(|h| 2.0 * f64::from(h));
            let part = SceneObject::new(Shape::Box { size }, 0.0, 0.0, yaw)
                .at_height(-0.5 * size[2])
                .tilted(pitch, roll)
                .with_appearance(appearance);
            SceneObject::new(Shape::Compound { parts: vec![part] }, centre[0], centre[1], 0.0).at_height(centre[2])
        };
        let r = &self.robot;
        let bz = BASE_HALF_M[2];
        all.push(boxed(r.base, [0.0, 0.0, BASE_CLEARANCE_M + bz], BASE_HALF_M, grey));
        all.push(boxed(r.base, [HIP_M[0], 0.0, BASE_CLEARANCE_M + 2.0 * bz + COLUMN_HALF_M[2]], COLUMN_HALF_M, grey));
        all.push(boxed(r.arm, [0.5 * ARM_LENGTH_M, 0.0, 0.0], [0.5 * ARM_LENGTH_M, 0.02, 0.02], grey));
        all.push(boxed(r.carriage, [PALM_X_M, 0.0, 0.0], PALM_HALF_M, dark));
        for f in r.fingers {
            all.push(boxed(f, [0.0; 3], FINGER_HALF_M, dark));
        }
        Ok(Scene::from_physics(all)?)
    }
}

/// The placed `object` moved to the body pose `pose` (whose frame is its base point turned by
/// its yaw): upright, the object itself; tilted, a compound of its parts tilted.
fn posed(object: &SceneObject, pose: &BodyPose) -> SceneObject {
    let [qx, qy, qz, qw] = pose.rotation_xyzw;
    let q = DQuat::from_xyzw(qx, qy, qz, qw);
    let (yaw, pitch, roll) = q.to_euler(EulerRot::ZYX);
    let [x, y, z] = pose.position_m;
    if pitch.abs() < 1e-3 && roll.abs() < 1e-3 {
        return SceneObject { x, y, z, yaw, ..object.clone() };
    }
    let parts: Vec<SceneObject> = match &object.shape {
        Shape::Compound { parts } => parts.clone(),
        _ => vec![SceneObject { x: 0.0, y: 0.0, z: 0.0, yaw: 0.0, fixed: false, ..object.clone() }],
    };
    let parts = parts
        .iter()
        .map(|part| {
            let rest = part.shape.rest_height_m();
            let c = q.mul_vec3(parry3d_f64::math::Vector::new(part.x, part.y, part.z + rest));
            let (py, pp, pr) =
                (q * DQuat::from_euler(EulerRot::ZYX, part.yaw, part.pitch, part.roll)).to_euler(EulerRot::ZYX);
            SceneObject { x: c.x, y: c.y, z: c.z - rest, yaw: py, pitch: pp, roll: pr, ..part.clone() }
        })
        .collect();
    SceneObject::new(Shape::Compound { parts }, x, y, 0.0).at_height(z).with_fixed(object.fixed)
}

fn build_robot(sets: &mut RapierSets, start: [f64; 3]) -> Robot {
    let groups = robot_groups();
    let yaw = Rotation::from_rotation_z(start[2] as f32);
    let base_pose = Pose::from_parts(Vector::new(start[0] as f32, start[1] as f32, 0.0), yaw);
    // Planar: the wheels carry it (no tipping, no lift), it turns about z only.
    let base = sets.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(base_pose)
            .locked_axes(
                LockedAxes::TRANSLATION_LOCKED_Z | LockedAxes::ROTATION_LOCKED_X | LockedAxes::ROTATION_LOCKED_Y,
            )
            .gravity_scale(0.0)
            .can_sleep(false),
    );
    let [bx, by, bz] = BASE_HALF_M;
    let mut colliders = vec![sets.colliders.insert_with_parent(
        ColliderBuilder::cuboid(bx, by, bz)
            .translation(Vector::new(0.0, 0.0, BASE_CLEARANCE_M + bz))
            .mass(BASE_MASS_KG - 2.0)
            .collision_groups(groups)
            .friction(FURNITURE_FRICTION),
        base,
        &mut sets.bodies,
    )];
    let [cx, cy, cz] = COLUMN_HALF_M;
    colliders.push(
        sets.colliders.insert_with_parent(
            ColliderBuilder::cuboid(cx, cy, cz)
                .translation(Vector::new(HIP_M[0], 0.0, BASE_CLEARANCE_M + 2.0 * bz + cz))
                .mass(2.0)
                .collision_groups(groups),
            base,
            &mut sets.bodies,
        ),
    );

    let hip = base_pose * Vector::from(HIP_M);
    // The arm: a beam whose collisions are left out (only the carriage and fingers touch the
    // world), so it carries mass and inertia only.
    let arm = sets.bodies.insert(RigidBodyBuilder::dynamic().pose(Pose::from_parts(hip, yaw)).can_sleep(false));
    sets.colliders.insert_with_parent(
        ColliderBuilder::cuboid(0.5 * ARM_LENGTH_M, 0.02, 0.02)
            .translation(Vector::new(0.5 * ARM_LENGTH_M, 0.0, 0.0))
            .mass(ARM_MASS_KG)
            .collision_groups(InteractionGroups::none())
            .solver_groups(InteractionGroups::none()),
        arm,
        &mut sets.bodies,
    );
    // Axis -y: a positive angle raises the arm's far end.
    let hip_joint = RevoluteJointBuilder::new(-Vector::Y)
        .local_anchor1(Vector::from(HIP_M))
        .local_anchor2(Vector::ZERO)
        .limits([HIP_LIMITS_RAD[0] as f32, HIP_LIMITS_RAD[1] as f32])
        .motor_model(MotorModel::ForceBased)
        .motor_position(HIP_HOME_RAD as f32, HIP_STIFFNESS_N_M_RAD, HIP_DAMPING_N_M_S_RAD)
        .motor_max_force(HIP_MAX_TORQUE_N_M)
        .contacts_enabled(false);
    let hip = sets.impulse_joints.insert(base, arm, hip_joint, true);

    let wrist = base_pose * (Vector::from(HIP_M) + Vector::new(ARM_LENGTH_M, 0.0, 0.0));
    // Kept level by the linkage: only its yaw is free.
    let carriage = sets.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(wrist, yaw))
            .locked_axes(LockedAxes::ROTATION_LOCKED_X | LockedAxes::ROTATION_LOCKED_Y)
            .can_sleep(false),
    );
    let [px, py, pz] = PALM_HALF_M;
    colliders.push(
        sets.colliders.insert_with_parent(
            ColliderBuilder::cuboid(px, py, pz)
                .translation(Vector::new(PALM_X_M, 0.0, 0.0))
                .mass(CARRIAGE_MASS_KG)
                .friction(FINGER_FRICTION)
                .restitution(0.0)
                .collision_groups(groups),
            carriage,
            &mut sets.bodies,
        ),
    );
    let wrist_joint = RevoluteJointBuilder::new(-Vector::Y)
        .local_anchor1(Vector::new(ARM_LENGTH_M, 0.0, 0.0))
        .local_anchor2(Vector::ZERO)
        .contacts_enabled(false);
    sets.impulse_joints.insert(arm, carriage, wrist_joint, true);

    let [fx, fy, fz] = FINGER_HALF_M;
    let offset = 0.5 * MAX_FINGER_GAP_M as f32 + fy;
    let mut fingers = [carriage; 2];
    let mut finger_joints = Vec::with_capacity(2);
    let mut finger_colliders = Vec::with_capacity(2);
    for (k, side) in [1.0f32, -1.0].into_iter().enumerate() {
        let at = Pose::from_parts(wrist, yaw) * Vector::new(FINGER_X_M, side * offset, 0.0);
        let finger = sets.bodies.insert(RigidBodyBuilder::dynamic().pose(Pose::from_parts(at, yaw)).can_sleep(false));
        let collider = sets.colliders.insert_with_parent(
            ColliderBuilder::cuboid(fx, fy, fz)
                .mass(FINGER_MASS_KG)
                .friction(FINGER_FRICTION)
                .restitution(0.0)
                .collision_groups(groups),
            finger,
            &mut sets.bodies,
        );
        colliders.push(collider);
        finger_colliders.push(collider);
        // The joint coordinate: the finger centre's distance from the palm's mid-plane.
        let joint = PrismaticJointBuilder::new(Vector::new(0.0, side, 0.0))
            .local_anchor1(Vector::new(FINGER_X_M, 0.0, 0.0))
            .local_anchor2(Vector::ZERO)
            .limits([0.5 * MIN_FINGER_GAP_M as f32 + fy, 0.5 * MAX_FINGER_GAP_M as f32 + fy])
            .motor_model(MotorModel::ForceBased)
            .motor_velocity(FINGER_SPEED_M_S, FINGER_MOTOR_DAMPING_N_S_M)
            .motor_max_force(FINGER_FORCE_N)
            .contacts_enabled(false);
        finger_joints.push(sets.impulse_joints.insert(carriage, finger, joint, true));
        fingers[k] = finger;
    }
    Robot {
        base,
        arm,
        carriage,
        fingers,
        hip,
        finger_joints: [finger_joints[0], finger_joints[1]],
        finger_colliders: [finger_colliders[0], finger_colliders[1]],
        colliders,
    }
}

/// The target and its clutter at the config's location, each from `rng` in order; checked
/// against the furniture and each other by the core.
fn place(
    specs: &[ObjectSpec],
    config: &HouseholdConfig,
    rng: &mut ChaCha8Rng,
) -> Result<(Vec<usize>, Vec<SceneObject>), SimError> {
    let loc = config.location.index();
    let z = support_z_m(loc);
    let y0 = location_y_m(loc);
    let yaw_for = |spec: &ObjectSpec, rng: &mut ChaCha8Rng| {
        if spec.squared {
            rng.random_range(-BOX_YAW_RAD..BOX_YAW_RAD)
        } else {
            rng.random_range(0.0..std::f64::consts::TAU)
        }
    };
    let make = |k: usize, x: f64, y: f64, yaw: f64| {
        let spec = &specs[k];
        let object = SceneObject::new(spec.shape.clone(), x, y, yaw).at_height(z);
        match spec.shape {
            Shape::Compound { .. } => object,
            _ => object.with_appearance(spec.appearance),
        }
    };
    let [x_lo, x_hi] = PLACE_X_M[loc];
    let h = PLACE_HALF_Y_M[loc];
    let target_spec = &specs[config.target];
    let (tx, ty) = (rng.random_range(x_lo..x_hi), y0 + rng.random_range(-h..h));
    let yaw = yaw_for(target_spec, rng);
    let mut placed = vec![make(config.target, tx, ty, yaw)];
    let mut ids = vec![config.target];
    // Clutter: other objects of the set in seeded order, alternately on each side of the
    // target; an object that finds no clear spot (a narrow fridge) gives way to the next.
    let mut others: Vec<usize> = (0..specs.len()).filter(|&k| k != config.target).collect();
    for i in (1..others.len()).rev() {
        others.swap(i, rng.random_range(0..=i));
    }
    let mut candidates = others.into_iter();
    while ids.len() <= config.clutter {
        let side = if ids.len() % 2 == 1 { 1.0 } else { -1.0 };
        let Some(k) = candidates.next() else {
            return Err(CoreError::invalid(
                "clutter",
                config.clutter,
                format!("no room beside the target at the {}", config.location.name()),
            )
            .into());
        };
        let reach = planar_radius_m(&target_spec.shape) + planar_radius_m(&specs[k].shape) + CLUTTER_GAP_M;
        for _ in 0..CLUTTER_TRIES {
            let dy = side * (reach + rng.random_range(0.0..CLUTTER_EXTRA_M));
            let dx = rng.random_range(-0.03..0.03);
            let yaw = yaw_for(&specs[k], rng);
            let candidate = make(k, (tx + dx).clamp(x_lo, x_hi), ty + dy, yaw);
            let mut all = furniture();
            all.extend(placed.iter().cloned());
            all.push(candidate.clone());
            if Scene::new(all).is_ok() {
                placed.push(candidate);
                ids.push(k);
                break;
            }
        }
    }
    let mut all = furniture();
    all.extend(placed.iter().cloned());
    Scene::new(all)?;
    Ok((ids, placed))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(seed: u64, location: Location, target: &str, clutter: usize) -> HouseholdWorld {
        let target = objects().iter().position(|s| s.name == target).expect("object in the set");
        HouseholdWorld::new(HouseholdConfig { seed, location, target, clutter })
            .expect("the shipped calibration builds")
    }

    #[test]
    fn the_hip_raises_the_tool_centre_point_and_the_encoders_count_the_wheels() {
        let mut w = world(1, Location::Floor, "tea_box", 0);
        let z0 = w.truth_tcp_m()[2];
        let mut o = w.observe();
        for _ in 0..10 {
            o = w.step(0.0, 0.0, 0.3, GripperCommand::Open).expect("raise");
        }
        assert!(o.hip_rad > 0.25 && w.truth_tcp_m()[2] > z0 + 0.2, "hip {} tcp {:?}", o.hip_rad, w.truth_tcp_m());
        let start = w.truth_base_pose();
        for _ in 0..10 {
            o = w.step(0.3, 0.0, 0.0, GripperCommand::Open).expect("drive");
        }
        // Stop: the chassis lags its wheels by the tyres' slip while accelerating and gets that
        // back while braking.
        for _ in 0..10 {
            o = w.step(0.0, 0.0, 0.0, GripperCommand::Open).expect("stop");
        }
        let end = w.truth_base_pose();
        let moved = (end[0] - start[0]).hypot(end[1] - start[1]);
        // The encoders see the true wheel turns; odometry reads them with the nominal radius.
        let expected = moved * WHEEL_RADIUS_NOMINAL_M / WHEEL_RADIUS_TRUE_M;
        assert!((o.odometry_forward_m - expected).abs() < 0.003, "{} vs {expected}", o.odometry_forward_m);
        assert!((o.time_s - 3.0).abs() < 1e-12);
    }

    #[test]
    fn the_same_config_and_commands_give_the_same_bits() {
        let run = || {
            let mut w = world(5, Location::Table, "mug", 2);
            let mut bits = Vec::new();
            for k in 0..15 {
                let g = if k > 8 { GripperCommand::Close } else { GripperCommand::Open };
                let o = w.step(0.2, 0.1, -0.1, g).expect("step");
                bits.extend(o.odometry.map(f64::to_bits));
                bits.push(o.finger_gap_m.to_bits());
            }
            bits.extend(w.truth_object_poses().iter().flat_map(BodyPose::to_bits));
            bits
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn bad_input_is_refused_by_name() {
        let bad = HouseholdWorld::new(HouseholdConfig { seed: 0, location: Location::Table, target: 10, clutter: 0 });
        assert!(bad.err().expect("target 10").to_string().contains("target"));
        let bad = HouseholdWorld::new(HouseholdConfig { seed: 0, location: Location::Table, target: 0, clutter: 3 });
        assert!(bad.err().expect("clutter 3").to_string().contains("clutter"));
        assert!(Location::by_name("kitchen").expect_err("kitchen").to_string().contains("kitchen"));
        assert!(GripperCommand::by_name("squeeze").expect_err("squeeze").to_string().contains("gripper"));
        let mut w = world(0, Location::Table, "tea_box", 0);
        for (f, t, h, name) in
            [(0.6, 0.0, 0.0, "forward_m_s"), (0.0, f64::NAN, 0.0, "turn_rad_s"), (0.0, 0.0, 1.0, "hip_rad_s")]
        {
            let e = w.step(f, t, h, GripperCommand::Open).expect_err("bad command");
            assert!(e.to_string().contains(name), "{e}");
        }
        assert!(w.set_neck_tilt(2.0).expect_err("tilt").to_string().contains("neck_tilt_rad"));
        assert!(w.held(-1.0).expect_err("duration").to_string().contains("duration_s"));
        assert!(w.push_object(1, 0.1, 0.0).expect_err("index").to_string().contains("index"));
        assert!(w.push_object(0, f64::NAN, 0.0).expect_err("dx").to_string().contains("dx_m"));
        assert!(w.push_object(0, 0.4, 0.4).expect_err("long").to_string().contains("dx_m, dy_m"));
    }

    #[test]
    fn a_push_moves_the_target_across_the_table_and_it_stays_there() {
        let mut w = world(3, Location::Table, "soda_can", 0);
        let before = w.truth_object_poses()[0].position_m;
        assert!((w.push_object(0, 0.06, -0.08).expect("push") - 0.1).abs() < 1e-12);
        for _ in 0..10 {
            w.step(0.0, 0.0, 0.0, GripperCommand::Open).expect("settle");
        }
        let after = w.truth_object_poses()[0].position_m;
        // f32 body poses: the displacement lands within a millimetre, the can still standing.
        assert!((after[0] - before[0] - 0.06).abs() < 1e-3 && (after[1] - before[1] + 0.08).abs() < 1e-3, "{after:?}");
        assert!((after[2] - before[2]).abs() < 1e-3, "{after:?}");
    }
}
