//! The Rapier state of the outdoor world: a height-field ground, fixed logs and trunks, and
//! the robot's box driven by clipped traction and slowed by grass drag.

use afford_core::terrain::{ObstacleKind, SurfaceClass, Terrain};
use rapier3d::prelude::*;

use crate::rapier::RapierSets;

use super::calibration::{
    BUMPER_FACE_TOLERANCE_M, CONTACT_DISTANCE_M, DENSE_GRASS_DRAG_N_S_M, DENSE_GRASS_RESISTANCE_N, DT_S,
    FOOTPRINT_SAMPLES, FRICTION, GRAVITY_M_S2, MAX_DRIVE_FORCE_N, MAX_YAW_TORQUE_NM, OBSTACLE_SINK_M, ROBOT_MASS_KG,
    ROBOT_SIZE_M, SOLVER_ITERATIONS, START_DROP_M, TALL_GRASS_DRAG_N_S_M, TALL_GRASS_RESISTANCE_N,
    TRACTION_STIFFNESS_N_S_M, YAW_TIME_CONSTANT_S,
};

/// What one physics step did, for the step report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepOutcome {
    /// The planar drive force was at its cap.
    pub(crate) saturated: bool,
    /// The robot's front face touched a fixed obstacle.
    pub(crate) bumper: bool,
}

/// Everything Rapier needs between steps, plus the workspaces of the pipeline.
pub(crate) struct PhysicsState {
    sets: RapierSets,
    pipeline: PhysicsPipeline,
    ccd: CCDSolver,
    robot: RigidBodyHandle,
    robot_collider: ColliderHandle,
    obstacle_colliders: Vec<ColliderHandle>,
}

/// The rotation taking Parry's Y-up height field (rows along local z, columns along local x)
/// to the world: local x -> world y, local y -> world z, local z -> world x. With it, Parry's
/// column-major `(row = ix, column = iy)` array is exactly the terrain's `iy * nx + ix` order.
fn heightfield_rotation() -> Rotation {
    Rotation::from_axis_angle(Vector::ONE.normalize(), std::f32::consts::TAU / 3.0)
}

impl PhysicsState {
    /// The terrain's ground and obstacles and the robot at `start = (x, y, yaw)`, resting on
    /// the ground.
    pub(crate) fn new(terrain: &Terrain, start: (f64, f64, f64)) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();

        let [x0, y0, x1, y1] = terrain.bounds_m();
        let ground = bodies.insert(RigidBodyBuilder::fixed().pose(Pose::from_parts(
            Vector::new((0.5 * (x0 + x1)) as f32, (0.5 * (y0 + y1)) as f32, 0.0),
            heightfield_rotation(),
        )));
        let heights = Array2::new(terrain.nx, terrain.ny, terrain.heights_m.clone());
        let scale = Vector::new((y1 - y0) as f32, 1.0, (x1 - x0) as f32);
        colliders.insert_with_parent(
            ColliderBuilder::heightfield_with_flags(heights, scale, HeightFieldFlags::FIX_INTERNAL_EDGES)
                .friction(FRICTION),
            ground,
            &mut bodies,
        );

        let obstacles = bodies.insert(RigidBodyBuilder::fixed());
        let obstacle_colliders = terrain
            .obstacles
            .iter()
            .map(|o| {
                let (x, y, r) = (o.x_m, o.y_m, o.radius_m);
                let (translation, rotation, half_length) = match o.kind {
                    ObstacleKind::Tree => {
                        // Where the camera sees it (Terrain::obstacle_center_m), the base sunk a
                        // little into the ground, the top unchanged.
                        let top_z = terrain.obstacle_center_m(o)[2] + 0.5 * o.length_m;
                        let half = 0.5 * (o.length_m + OBSTACLE_SINK_M);
                        let rotation = Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2);
                        (Vector::new(x as f32, y as f32, (top_z - half) as f32), rotation, half)
                    }
                    ObstacleKind::Log => {
                        // Where the camera sees it (Terrain::obstacle_center_m), sunk a little so
                        // that gentle relief under its ends leaves no gap to drive under.
                        let z = terrain.obstacle_center_m(o)[2] - OBSTACLE_SINK_M;
                        let rotation = Rotation::from_rotation_z((o.yaw_rad - std::f64::consts::FRAC_PI_2) as f32);
                        (Vector::new(x as f32, y as f32, z as f32), rotation, 0.5 * o.length_m)
                    }
                };
                colliders.insert_with_parent(
                    ColliderBuilder::cylinder(half_length as f32, r as f32)
                        .position(Pose::from_parts(translation, rotation))
                        .friction(FRICTION),
                    obstacles,
                    &mut bodies,
                )
            })
            .collect();

        let [lx, ly, lz] = ROBOT_SIZE_M.map(|v| v as f32);
        let (x, y, yaw) = start;
        let z = terrain.surface_height_at(x, y) + 0.5 * ROBOT_SIZE_M[2] + START_DROP_M;
        let robot = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(x as f32, y as f32, z as f32))
                .rotation(Vector::new(0.0, 0.0, yaw as f32))
                .can_sleep(false),
        );
        let robot_collider = colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.5 * lx, 0.5 * ly, 0.5 * lz)
                .density(ROBOT_MASS_KG / (lx * ly * lz))
                .friction(0.0)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0),
            robot,
            &mut bodies,
        );

        PhysicsState {
            sets: RapierSets::new(DT_S, SOLVER_ITERATIONS, bodies, colliders),
            pipeline: PhysicsPipeline::new(),
            ccd: CCDSolver::new(),
            robot,
            robot_collider,
            obstacle_colliders,
        }
    }

    /// The robot's pose `[x, y, z, yaw, pitch, roll]` (m, rad; Z-Y-X Euler angles, pitch
    /// positive nose down, roll positive left side up).
    pub(crate) fn pose6(&self) -> [f64; 6] {
        let body = &self.sets.bodies[self.robot];
        let t = body.translation();
        let r = body.rotation();
        let (fwd, left, up) = (r * Vector::X, r * Vector::Y, r * Vector::Z);
        let yaw = f64::from(fwd.y).atan2(f64::from(fwd.x));
        let pitch = f64::from(-fwd.z).clamp(-1.0, 1.0).asin();
        let roll = f64::from(left.z).atan2(f64::from(up.z));
        [f64::from(t.x), f64::from(t.y), f64::from(t.z), yaw, pitch, roll]
    }

    /// Fractions of the footprint over tall and dense grass, from [`FOOTPRINT_SAMPLES`] body
    /// points at planar pose `(x, y, yaw)`.
    fn grass_cover(terrain: &Terrain, x: f64, y: f64, yaw: f64) -> (f32, f32) {
        let [nu, nv] = FOOTPRINT_SAMPLES;
        let (c, s) = (yaw.cos(), yaw.sin());
        let (mut tall, mut dense) = (0usize, 0usize);
        for i in 0..nu {
            let u = ((i as f64 + 0.5) / nu as f64 - 0.5) * ROBOT_SIZE_M[0];
            for j in 0..nv {
                let v = ((j as f64 + 0.5) / nv as f64 - 0.5) * ROBOT_SIZE_M[1];
                match terrain.surface_at(x + u * c - v * s, y + u * s + v * c) {
                    SurfaceClass::Ground => {}
                    SurfaceClass::TallGrass => tall += 1,
                    SurfaceClass::DenseGrass => dense += 1,
                }
            }
        }
        let n = (nu * nv) as f32;
        (tall as f32 / n, dense as f32 / n)
    }

    /// One physics step driving toward `speed_m_s` along the heading and `yaw_rate_rad_s`
    /// about the body's up axis, with the grass of `terrain` resisting. `pose` is the current
    /// [`Self::pose6`], which the caller already holds.
    pub(crate) fn drive_step(
        &mut self,
        terrain: &Terrain,
        pose: [f64; 6],
        speed_m_s: f32,
        yaw_rate_rad_s: f32,
    ) -> StepOutcome {
        let [x, y, _, yaw, _, _] = pose;
        let (tall, dense) = Self::grass_cover(terrain, x, y, yaw);
        let mass = ROBOT_MASS_KG;
        let [lx, ly, _] = ROBOT_SIZE_M.map(|v| v as f32);
        let yaw_inertia = mass * (lx * lx + ly * ly) / 12.0;
        let body = &mut self.sets.bodies[self.robot];
        let rotation = *body.rotation();
        let (fwd, up) = (rotation * Vector::X, rotation * Vector::Z);
        // The velocity in the body's ground plane (perpendicular to its up axis).
        let v = body.linvel();
        let v_plane = v - up * v.dot(up);
        let traction = (fwd * speed_m_s - v_plane) * TRACTION_STIFFNESS_N_S_M;
        let saturated = traction.length() >= MAX_DRIVE_FORCE_N;
        let drive = traction.clamp_length_max(MAX_DRIVE_FORCE_N);
        // Grass acts on the velocity the drive is about to give: viscous drag first, then the
        // stems' bending resistance against forward motion, which can at most stop the body.
        let v_driven = v_plane + drive * (DT_S / mass);
        let drag = tall * TALL_GRASS_DRAG_N_S_M + dense * DENSE_GRASS_DRAG_N_S_M;
        let v_dragged = v_driven * (1.0 - (drag * DT_S / mass).min(1.0));
        let resistance = tall * TALL_GRASS_RESISTANCE_N + dense * DENSE_GRASS_RESISTANCE_N;
        let forward = v_dragged.dot(fwd).max(0.0);
        let stop = (resistance * DT_S).min(mass * forward);
        let grass_impulse = (v_dragged - v_driven) * mass - fwd * stop;
        body.apply_impulse(drive * DT_S + grass_impulse, true);
        let yaw_rate = body.angvel().dot(up);
        let torque = (yaw_inertia * (yaw_rate_rad_s - yaw_rate) / YAW_TIME_CONSTANT_S)
            .clamp(-MAX_YAW_TORQUE_NM, MAX_YAW_TORQUE_NM);
        body.apply_torque_impulse(up * (torque * DT_S), true);
        self.sets.step(GRAVITY_M_S2, &mut self.pipeline, &mut self.ccd);
        StepOutcome { saturated, bumper: self.front_contact() }
    }

    /// Whether the robot is in active contact (the solver holds constraints) with a fixed
    /// obstacle at a manifold point on its front face, read from the narrow phase.
    fn front_contact(&self) -> bool {
        let front = 0.5 * ROBOT_SIZE_M[0] - BUMPER_FACE_TOLERANCE_M;
        let robot = self.robot_collider;
        self.sets.narrow_phase.contact_pairs_with(robot).any(|pair| {
            let robot_is_first = pair.collider1 == robot;
            let other = if robot_is_first { pair.collider2 } else { pair.collider1 };
            self.obstacle_colliders.contains(&other)
                && pair.has_any_active_contact()
                && pair.manifolds().iter().any(|m| {
                    m.points.iter().any(|p| {
                        let local = if robot_is_first { p.local_p1 } else { p.local_p2 };
                        p.dist <= CONTACT_DISTANCE_M && f64::from(local.x) >= front
                    })
                })
        })
    }
}
