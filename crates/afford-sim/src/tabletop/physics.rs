//! The Rapier state of the tabletop world: ground, table, objects and the hand (a palm driven
//! by a force-limited Cartesian velocity controller, two fingers on motorised prismatic joints).

use afford_core::scene::{SceneObject, Shape};
use rapier3d::prelude::*;

use super::calibration::{
    table_objects, ObjectSpec, ANGULAR_DAMPING_PER_S, DRIVE_TIME_CONSTANT_S, DT_S, FINGER_FORCE_N, FINGER_FRICTION,
    FINGER_HALF_M, FINGER_MASS_KG, FINGER_MOTOR_DAMPING_N_S_M, FINGER_SPEED_M_S, GRAVITY_M_S2,
    MAX_END_EFFECTOR_FORCE_N, MAX_FINGER_GAP_M, MIN_FINGER_GAP_M, PALM_HALF_M, PALM_MASS_KG, SOLVER_ITERATIONS,
    TABLE_FRICTION, TCP_ABOVE_TIPS_M,
};
use crate::rapier::RapierSets;

/// Height of the palm's centre above the tool centre point (m).
pub(crate) fn palm_above_tcp_m() -> f64 {
    -TCP_ABOVE_TIPS_M + 2.0 * f64::from(FINGER_HALF_M[2]) + f64::from(PALM_HALF_M[2])
}

/// Height of the fingers' centres below the palm's centre (m).
fn finger_below_palm_m() -> f32 {
    PALM_HALF_M[2] + FINGER_HALF_M[2]
}

/// The hand's bodies and joints.
#[derive(Clone)]
pub(crate) struct Hand {
    pub(crate) palm: RigidBodyHandle,
    /// The finger on the palm's +y side, then the one on its -y side.
    pub(crate) fingers: [RigidBodyHandle; 2],
    pub(crate) joints: [ImpulseJointHandle; 2],
    /// Every collider of the palm and fingers.
    pub(crate) colliders: Vec<ColliderHandle>,
}

/// Everything Rapier needs between steps.
#[derive(Clone)]
pub(crate) struct TablePhysics {
    pub(crate) sets: RapierSets,
    pub(crate) objects: Vec<RigidBodyHandle>,
    pub(crate) hand: Hand,
    pipeline_steps: u64,
}

fn f32v(v: parry3d_f64::math::Vector) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

pub(crate) fn f32pose(pose: parry3d_f64::math::Pose) -> Pose {
    let r = pose.rotation;
    Pose::from_parts(f32v(pose.translation), Rotation::from_xyzw(r.x as f32, r.y as f32, r.z as f32, r.w as f32))
}

/// The colliders of one object in the frame of its [`SceneObject::parry_pose`]: native shapes
/// for box, sphere and cylinder, and for a compound its parts' pieces.
pub(crate) fn object_colliders(object: &SceneObject) -> Vec<ColliderBuilder> {
    match object.shape {
        Shape::Box { size } => {
            vec![ColliderBuilder::cuboid(0.5 * size[0] as f32, 0.5 * size[1] as f32, 0.5 * size[2] as f32)]
        }
        Shape::Sphere { radius } => vec![ColliderBuilder::ball(radius as f32)],
        Shape::Cylinder { radius, length, .. } => vec![ColliderBuilder::cylinder(0.5 * length as f32, radius as f32)],
        _ => object
            .parry_local_pieces()
            .into_iter()
            .filter_map(|(pose, shape)| {
                let builder = if let Some(c) = shape.as_cuboid() {
                    let h = c.half_extents;
                    ColliderBuilder::cuboid(h.x as f32, h.y as f32, h.z as f32)
                } else if let Some(c) = shape.as_cylinder() {
                    ColliderBuilder::cylinder(c.half_height as f32, c.radius as f32)
                } else if let Some(b) = shape.as_ball() {
                    ColliderBuilder::ball(b.radius as f32)
                } else if let Some(hull) = shape.as_convex_polyhedron() {
                    let points: Vec<Vector> = hull.points().iter().map(|&p| f32v(p)).collect();
                    ColliderBuilder::convex_hull(&points)?
                } else {
                    return None;
                };
                Some(builder.position(f32pose(pose)))
            })
            .collect(),
    }
}

impl TablePhysics {
    /// Ground, table, `objects` (placed, with their `specs`) at rest and the hand with its tool
    /// centre point at `tcp_m`, fingers `gap_m` apart and closing.
    pub(crate) fn new(objects: &[SceneObject], specs: &[ObjectSpec], tcp_m: [f64; 3], gap_m: f64) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();

        let ground = bodies.insert(RigidBodyBuilder::fixed());
        colliders.insert_with_parent(
            ColliderBuilder::new(SharedShape::halfspace(Vector::Z)).friction(TABLE_FRICTION),
            ground,
            &mut bodies,
        );
        for part in table_objects() {
            let body = bodies.insert(RigidBodyBuilder::fixed().pose(f32pose(part.parry_pose())));
            for collider in object_colliders(&part) {
                colliders.insert_with_parent(collider.friction(TABLE_FRICTION), body, &mut bodies);
            }
        }

        let objects = objects
            .iter()
            .zip(specs)
            .map(|(object, spec)| {
                let builder = if object.fixed { RigidBodyBuilder::fixed() } else { RigidBodyBuilder::dynamic() };
                let body = bodies.insert(
                    builder.pose(f32pose(object.parry_pose())).angular_damping(ANGULAR_DAMPING_PER_S).can_sleep(true),
                );
                for collider in object_colliders(object) {
                    let collider = collider.density(spec.density_kg_m3).friction(spec.friction).restitution(0.0);
                    colliders.insert_with_parent(collider, body, &mut bodies);
                }
                body
            })
            .collect();

        let mut sets = RapierSets::new(DT_S, SOLVER_ITERATIONS, bodies, colliders);
        let hand = Self::build_hand(&mut sets, tcp_m, gap_m);
        TablePhysics { sets, objects, hand, pipeline_steps: 0 }
    }

    fn build_hand(sets: &mut RapierSets, tcp_m: [f64; 3], gap_m: f64) -> Hand {
        let palm_center = Vector::new(tcp_m[0] as f32, tcp_m[1] as f32, (tcp_m[2] + palm_above_tcp_m()) as f32);
        // Supported by the arm (no gravity) and held level by it (no rotation).
        let palm = sets.bodies.insert(
            RigidBodyBuilder::dynamic().translation(palm_center).gravity_scale(0.0).lock_rotations().can_sleep(false),
        );
        let [px, py, pz] = PALM_HALF_M;
        let mut colliders = vec![sets.colliders.insert_with_parent(
            ColliderBuilder::cuboid(px, py, pz).mass(PALM_MASS_KG).friction(FINGER_FRICTION).restitution(0.0),
            palm,
            &mut sets.bodies,
        )];
        let [fx, fy, fz] = FINGER_HALF_M;
        let offset = 0.5 * gap_m as f32 + fy;
        let below = finger_below_palm_m();
        let mut fingers = [palm; 2];
        let mut joints = Vec::with_capacity(2);
        for (k, side) in [1.0f32, -1.0].into_iter().enumerate() {
            let finger = sets.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(palm_center + Vector::new(0.0, side * offset, -below))
                    .gravity_scale(0.0)
                    .lock_rotations()
                    .can_sleep(false),
            );
            colliders.push(sets.colliders.insert_with_parent(
                ColliderBuilder::cuboid(fx, fy, fz).mass(FINGER_MASS_KG).friction(FINGER_FRICTION).restitution(0.0),
                finger,
                &mut sets.bodies,
            ));
            // The joint coordinate is the finger's centre's distance from the palm's mid-plane:
            // half the gap plus half a finger's thickness.
            let joint = PrismaticJointBuilder::new(Vector::new(0.0, side, 0.0))
                .local_anchor1(Vector::new(0.0, 0.0, -below))
                .local_anchor2(Vector::ZERO)
                .limits([0.5 * MIN_FINGER_GAP_M as f32 + fy, 0.5 * MAX_FINGER_GAP_M as f32 + fy])
                .motor_model(MotorModel::ForceBased)
                .motor_velocity(-FINGER_SPEED_M_S, FINGER_MOTOR_DAMPING_N_S_M)
                .motor_max_force(FINGER_FORCE_N)
                .contacts_enabled(false);
            joints.push(sets.impulse_joints.insert(palm, finger, joint, true));
            fingers[k] = finger;
        }
        Hand { palm, fingers, joints: [joints[0], joints[1]], colliders }
    }

    /// The tool centre point (m).
    pub(crate) fn tcp_m(&self) -> [f64; 3] {
        let t = self.sets.bodies[self.hand.palm].translation();
        [f64::from(t.x), f64::from(t.y), f64::from(t.z) - palm_above_tcp_m()]
    }

    /// The gap between the fingers' inner faces (m), measured across the palm (its y axis).
    pub(crate) fn finger_gap_m(&self) -> f64 {
        let [a, b] = self.hand.fingers.map(|f| f64::from(self.sets.bodies[f].translation().y));
        a - b - 2.0 * f64::from(FINGER_HALF_M[1])
    }

    /// Drives both fingers' motors: opening (`true`) or closing, with the fixed force.
    pub(crate) fn set_gripper(&mut self, open: bool) {
        let velocity = if open { FINGER_SPEED_M_S } else { -FINGER_SPEED_M_S };
        for handle in self.hand.joints {
            if let Some(joint) = self.sets.impulse_joints.get_mut(handle, true) {
                joint.data.set_motor_velocity(JointAxis::LinX, velocity, FINGER_MOTOR_DAMPING_N_S_M);
            }
        }
    }

    /// One step with the palm driven toward `v_des_m_s`; returns the net contact force on the
    /// hand (palm and fingers) from everything else during the step (N), as a wrist force sensor
    /// reads it.
    pub(crate) fn step(&mut self, pipeline: &mut PhysicsPipeline, ccd: &mut CCDSolver, v_des_m_s: [f64; 3]) -> Vector {
        let mass = PALM_MASS_KG + 2.0 * FINGER_MASS_KG;
        let palm = &mut self.sets.bodies[self.hand.palm];
        let v_des = Vector::new(v_des_m_s[0] as f32, v_des_m_s[1] as f32, v_des_m_s[2] as f32);
        let force =
            ((v_des - palm.linvel()) * (mass / DRIVE_TIME_CONSTANT_S)).clamp_length_max(MAX_END_EFFECTOR_FORCE_N);
        palm.apply_impulse(force * DT_S, true);
        self.sets.step(GRAVITY_M_S2, pipeline, ccd);
        self.pipeline_steps += 1;
        self.hand_contact_force_n()
    }

    /// The net contact force on the hand's colliders from colliders that are not the hand's (N).
    fn hand_contact_force_n(&self) -> Vector {
        let mut impulse = Vector::ZERO;
        for &collider in &self.hand.colliders {
            for pair in self.sets.narrow_phase.contact_pairs_with(collider) {
                let (ours_first, other) =
                    if pair.collider1 == collider { (true, pair.collider2) } else { (false, pair.collider1) };
                if self.hand.colliders.contains(&other) || !pair.has_any_active_contact() {
                    continue;
                }
                // Normals point from collider1 to collider2: the first is pushed along -normal.
                let j = pair.total_impulse();
                impulse += if ours_first { -j } else { j };
            }
        }
        impulse / DT_S
    }

    /// Steps taken since construction.
    pub(crate) fn steps_taken(&self) -> u64 {
        self.pipeline_steps
    }
}
