//! The Rapier state of a traversability world, cloneable as a whole so that every action can
//! be tried from the same initial state.

use afford_core::scene::{SceneObject, Shape};
use rapier3d::prelude::*;

use crate::rapier::RapierSets;

use super::calibration::{
    DRIVE_TIME_CONSTANT_S, DT_S, FRICTION, GRAVITY_M_S2, MAX_DRIVE_FORCE_N, MAX_YAW_TORQUE_NM, OBJECT_DENSITY_KG_M3,
    ROBOT_MASS_KG, ROBOT_SIZE_M, SOLVER_ITERATIONS,
};

/// Everything Rapier needs between steps. The pipeline and CCD solver are workspaces, so a
/// clone gets fresh ones and continues bit for bit like the original.
#[derive(Clone)]
pub(crate) struct PhysicsState {
    pub(crate) sets: RapierSets,
    pub(crate) robot: RigidBodyHandle,
    pub(crate) objects: Vec<RigidBodyHandle>,
}

/// The rotation of a scene object's Rapier body (Rapier's cylinders and capsules run along
/// local y); the frame of [`SceneObject::parry_pose`], in f32.
pub(crate) fn object_rotation(object: &SceneObject) -> Rotation {
    let yaw = object.yaw as f32;
    match object.shape {
        Shape::Cylinder { lying: false, .. } | Shape::Capsule { lying: false, .. } => {
            Rotation::from_rotation_z(yaw) * Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2)
        }
        Shape::Cylinder { lying: true, .. } | Shape::Capsule { lying: true, .. } => {
            Rotation::from_rotation_z(yaw - std::f32::consts::FRAC_PI_2)
        }
        _ => Rotation::from_rotation_z(yaw),
    }
}

fn to_f32(v: parry3d_f64::math::Vector) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// The colliders of one object's body: the native shape for the classic primitives and the
/// capsule (cylinders and balls are native too), convex hulls for the ellipsoid and frustum, and
/// for the hollow cylinder a compound of convex wall segments and a disc (its bottom), all from
/// afford-core's [`SceneObject::parry_local_pieces`].
fn object_colliders(object: &SceneObject) -> Vec<ColliderBuilder> {
    let builders = match object.shape {
        Shape::Box { size } => {
            vec![ColliderBuilder::cuboid(0.5 * size[0] as f32, 0.5 * size[1] as f32, 0.5 * size[2] as f32)]
        }
        Shape::Sphere { radius } => vec![ColliderBuilder::ball(radius as f32)],
        Shape::Cylinder { radius, length, .. } => vec![ColliderBuilder::cylinder(0.5 * length as f32, radius as f32)],
        Shape::Capsule { radius, length, .. } => {
            vec![ColliderBuilder::capsule_y((0.5 * length - radius).max(0.0) as f32, radius as f32)]
        }
        _ => object
            .parry_local_pieces()
            .into_iter()
            .filter_map(|(pose, shape)| {
                let builder = if let Some(hull) = shape.as_convex_polyhedron() {
                    let points: Vec<Vector> = hull.points().iter().map(|&p| to_f32(p)).collect();
                    ColliderBuilder::convex_hull(&points)?
                } else if let Some(c) = shape.as_cylinder() {
                    ColliderBuilder::cylinder(c.half_height as f32, c.radius as f32)
                } else if let Some(b) = shape.as_ball() {
                    ColliderBuilder::ball(b.radius as f32)
                } else {
                    return None;
                };
                let r = pose.rotation;
                let rotation = Rotation::from_xyzw(r.x as f32, r.y as f32, r.z as f32, r.w as f32);
                Some(builder.position(Pose::from_parts(to_f32(pose.translation), rotation)))
            })
            .collect(),
    };
    builders.into_iter().map(|b| b.density(OBJECT_DENSITY_KG_M3).friction(FRICTION).restitution(0.0)).collect()
}

impl PhysicsState {
    /// Ground, the robot at `robot_pose = (x, y, yaw)` and the objects at rest.
    pub(crate) fn new(objects: &[SceneObject], robot_pose: (f64, f64, f64)) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();

        let ground = bodies.insert(RigidBodyBuilder::fixed());
        colliders.insert_with_parent(
            ColliderBuilder::new(SharedShape::halfspace(Vector::Z)).friction(FRICTION),
            ground,
            &mut bodies,
        );

        let [lx, ly, lz] = ROBOT_SIZE_M.map(|v| v as f32);
        let (x, y, yaw) = robot_pose;
        let robot = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(x as f32, y as f32, 0.5 * lz))
                .rotation(Vector::new(0.0, 0.0, yaw as f32))
                .enabled_rotations(false, false, true)
                .can_sleep(false),
        );
        let robot_volume = lx * ly * lz;
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.5 * lx, 0.5 * ly, 0.5 * lz)
                .density(ROBOT_MASS_KG / robot_volume)
                .friction(0.0)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0),
            robot,
            &mut bodies,
        );

        let objects = objects
            .iter()
            .map(|object| {
                let [cx, cy, cz] = object.center_m();
                // Fixed objects (scenery, an object fixed to its table) never move.
                let builder = if object.fixed { RigidBodyBuilder::fixed() } else { RigidBodyBuilder::dynamic() };
                let body = bodies.insert(
                    builder
                        .pose(Pose::from_parts(Vector::new(cx as f32, cy as f32, cz as f32), object_rotation(object)))
                        // Objects start at rest on the ground, so they start asleep: Rapier
                        // wakes an island as soon as an awake body touches it, and steps with
                        // only the robot awake cost a fraction of a full step.
                        .can_sleep(true)
                        .sleeping(true),
                );
                for collider in object_colliders(object) {
                    colliders.insert_with_parent(collider, body, &mut bodies);
                }
                body
            })
            .collect();

        PhysicsState { sets: RapierSets::new(DT_S, SOLVER_ITERATIONS, bodies, colliders), robot, objects }
    }

    /// The robot's planar pose `(x, y, yaw)`.
    pub(crate) fn robot_pose(&self) -> (f64, f64, f64) {
        let body = &self.sets.bodies[self.robot];
        let t = body.translation();
        let heading = body.rotation() * Vector::X;
        (f64::from(t.x), f64::from(t.y), f64::from(heading.y.atan2(heading.x)))
    }

    /// Teleports the robot to `(x, y, yaw)` at rest (its height unchanged).
    pub(crate) fn place_robot(&mut self, x: f64, y: f64, yaw: f64) {
        let body = &mut self.sets.bodies[self.robot];
        let z = body.translation().z;
        body.set_position(
            Pose::from_parts(Vector::new(x as f32, y as f32, z), Rotation::from_rotation_z(yaw as f32)),
            true,
        );
        body.set_linvel(Vector::ZERO, true);
        body.set_angvel(Vector::ZERO, true);
    }

    /// One physics step, driving the robot toward `speed_m_s` along its heading and
    /// `yaw_rate_rad_s` about z. `pipeline` and `ccd` are workspaces reused across steps.
    pub(crate) fn drive_step(
        &mut self,
        pipeline: &mut PhysicsPipeline,
        ccd: &mut CCDSolver,
        speed_m_s: f32,
        yaw_rate_rad_s: f32,
    ) {
        let mass = ROBOT_MASS_KG;
        let [lx, ly, _] = ROBOT_SIZE_M.map(|v| v as f32);
        let yaw_inertia = mass * (lx * lx + ly * ly) / 12.0;
        let body = &mut self.sets.bodies[self.robot];
        let heading = body.rotation() * Vector::X;
        let planar_heading = Vector::new(heading.x, heading.y, 0.0).normalize_or_zero();
        let v = body.linvel();
        let error = planar_heading * speed_m_s - Vector::new(v.x, v.y, 0.0);
        let force = (error * (mass / DRIVE_TIME_CONSTANT_S)).clamp_length_max(MAX_DRIVE_FORCE_N);
        let torque = (yaw_inertia * (yaw_rate_rad_s - body.angvel().z) / DRIVE_TIME_CONSTANT_S)
            .clamp(-MAX_YAW_TORQUE_NM, MAX_YAW_TORQUE_NM);
        body.apply_impulse(force * DT_S, true);
        body.apply_torque_impulse(Vector::new(0.0, 0.0, torque * DT_S), true);
        self.sets.step(GRAVITY_M_S2, pipeline, ccd);
    }
}
