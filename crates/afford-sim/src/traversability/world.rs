use std::collections::BTreeSet;
use std::sync::OnceLock;

use afford_core::prelude::{RangeImage, RobotPose, ScanOptions, Scanner, Scene, SceneObject, Shape};
use parry3d_f64::math::{Pose as PoseF64, Vector as VectorF64};
use parry3d_f64::query;
use parry3d_f64::shape::Cuboid;
use rapier3d::prelude::{CCDSolver, PhysicsPipeline, Vector};

use super::actions::{Action, ACTIONS};
use super::calibration::{action_steps, ROBOT_SIZE_M, SUCCESS_FRACTION};
use super::physics::PhysicsState;
use crate::SimError;

/// What one action did.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionOutcome {
    /// The action's name.
    pub action: &'static str,
    /// `displacement_m >= SUCCESS_FRACTION * expected_displacement_m` and, for a sharp turn
    /// ([`Action::is_sharp_turn`]), the heading changed by at least `SUCCESS_FRACTION` of
    /// `expected_heading_change_rad`.
    pub success: bool,
    /// Planar distance between the robot's start and end positions (m).
    pub displacement_m: f64,
    /// The same action's displacement in free space (m).
    pub expected_displacement_m: f64,
    /// Heading change from start to end (rad, positive left, wrapped to (-pi, pi]).
    pub heading_change_rad: f64,
    /// The same action's heading change in free space (rad).
    pub expected_heading_change_rad: f64,
    /// Indices of the objects the robot touched, ascending.
    pub contacts: Vec<usize>,
    /// The robot's pose at the end of the action.
    pub final_pose: RobotPose,
}

/// One rigid body's dynamic state as Rapier holds it (f32): what a clone must carry over for
/// the clone to continue bit for bit like the original.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// The body's origin in the world frame (m).
    pub translation_m: [f32; 3],
    /// The body's orientation as a unit quaternion `(x, y, z, w)`.
    pub rotation_xyzw: [f32; 4],
    /// Linear velocity (m/s).
    pub linvel_m_s: [f32; 3],
    /// Angular velocity (rad/s).
    pub angvel_rad_s: [f32; 3],
}

impl BodyState {
    /// The raw bits of every field, for bit-for-bit comparisons (`-0.0 != 0.0`, NaN == NaN).
    pub fn to_bits(&self) -> [u32; 13] {
        let mut bits = [0; 13];
        let values =
            self.translation_m.iter().chain(&self.rotation_xyzw).chain(&self.linvel_m_s).chain(&self.angvel_rad_s);
        for (bit, value) in bits.iter_mut().zip(values) {
            *bit = value.to_bits();
        }
        bits
    }
}

/// A flat world with a Kurt3D-like robot and objects resting on the ground.
///
/// Every action is tried from a clone of the whole Rapier state, so
/// [`TraversabilityWorld::try_action`] leaves the world unchanged and all seven actions of an
/// episode start from the same state.
#[derive(Clone)]
pub struct TraversabilityWorld {
    state: PhysicsState,
    placed: Vec<SceneObject>,
}

impl TraversabilityWorld {
    /// The robot at the origin facing +x among `objects`.
    ///
    /// # Errors
    /// Invalid or overlapping objects, or an object overlapping the robot's body.
    pub fn new(objects: Vec<SceneObject>) -> Result<Self, SimError> {
        let scene = Scene::new(objects)?;
        if let Some(index) = scene.objects().iter().position(overlaps_robot_at_origin) {
            return Err(SimError::OverlapsRobot { index });
        }
        let placed = scene.objects().to_vec();
        Ok(TraversabilityWorld { state: PhysicsState::new(&placed, (0.0, 0.0, 0.0)), placed })
    }

    /// The objects as placed at creation.
    pub fn objects(&self) -> &[SceneObject] {
        &self.placed
    }

    /// The robot's current pose.
    pub fn robot_pose(&self) -> RobotPose {
        let (x, y, yaw) = self.state.robot_pose();
        RobotPose::new(x, y, yaw)
    }

    /// The robot's body state, then every object's in creation order.
    pub fn body_states(&self) -> Vec<BodyState> {
        std::iter::once(self.state.robot)
            .chain(self.state.objects.iter().copied())
            .map(|handle| {
                let body = &self.state.sets.bodies[handle];
                let (t, q, v, w) = (body.translation(), body.rotation(), body.linvel(), body.angvel());
                BodyState {
                    translation_m: [t.x, t.y, t.z],
                    rotation_xyzw: [q.x, q.y, q.z, q.w],
                    linvel_m_s: [v.x, v.y, v.z],
                    angvel_rad_s: [w.x, w.y, w.z],
                }
            })
            .collect()
    }

    /// The objects where they are now, as a scanner scene (each at its rest height, with the
    /// heading of its body; a lying cylinder's axis and an upright one's stay as they were
    /// because rotations that would tip them need more force than the robot has).
    pub fn current_scene(&self) -> Result<Scene, SimError> {
        let objects = self
            .placed
            .iter()
            .zip(&self.state.objects)
            .map(|(object, &handle)| {
                let body = &self.state.sets.bodies[handle];
                let t = body.translation();
                let axis = match object.shape {
                    Shape::Cylinder { lying: true, .. } | Shape::Capsule { lying: true, .. } => {
                        body.rotation() * Vector::Y
                    }
                    _ => body.rotation() * Vector::X,
                };
                let yaw = match object.shape {
                    Shape::Sphere { .. } => object.yaw,
                    _ => f64::from(axis.y).atan2(f64::from(axis.x)),
                };
                // Base height, fixedness and appearance stay as placed.
                SceneObject { x: f64::from(t.x), y: f64::from(t.y), yaw, ..object.clone() }
            })
            .collect();
        Ok(Scene::from_physics(objects)?)
    }

    /// Scans the world's current objects from the robot's pose (the robot itself is never seen).
    pub fn scan(&self, scanner: &Scanner, options: &ScanOptions) -> Result<RangeImage, SimError> {
        Ok(scanner.scan(&self.current_scene()?, self.robot_pose(), options)?)
    }

    /// [`TraversabilityWorld::scan`] into an existing image, reusing its buffers.
    pub fn scan_into(&self, scanner: &Scanner, options: &ScanOptions, image: &mut RangeImage) -> Result<(), SimError> {
        Ok(scanner.scan_into(&self.current_scene()?, self.robot_pose(), options, image)?)
    }

    /// Tries action `name` on a clone of the world; `self` is unchanged.
    pub fn try_action(&self, name: &str) -> Result<ActionOutcome, SimError> {
        let (index, _) = Action::by_name(name)?;
        let mut clone = self.clone();
        Ok(clone.run(index))
    }

    /// Tries a move that is not one of the seven (any wheel-speed pair, for calibrating the
    /// actions) on a clone of the world, judged against its own free-space run; `self` is
    /// unchanged.
    pub fn try_custom_action(&self, action: &Action) -> ActionOutcome {
        let mut free = TraversabilityWorld { state: PhysicsState::new(&[], (0.0, 0.0, 0.0)), placed: vec![] };
        let (expected_displacement_m, _, expected_end) = free.simulate(action);
        let mut clone = self.clone();
        clone.judge(action, (expected_displacement_m, expected_end.yaw))
    }

    /// Tries all seven actions from the current state, in `ACTIONS` order.
    pub fn try_all_actions(&self) -> Vec<ActionOutcome> {
        (0..ACTIONS.len()).map(|i| self.clone().run(i)).collect()
    }

    /// Puts the robot down at rest at `pose`, leaving every object where it is now: what an
    /// experimenter does by lifting the robot (the controller is not told).
    ///
    /// # Errors
    /// A non-finite pose, or one where the robot's body would overlap an object as it is now.
    pub fn place_robot(&mut self, pose: RobotPose) -> Result<(), SimError> {
        pose.validate()?;
        if let Some(index) = self.current_scene()?.objects().iter().position(|o| overlaps_robot_at(o, pose)) {
            return Err(SimError::OverlapsRobot { index });
        }
        self.state.place_robot(pose.x, pose.y, pose.yaw);
        Ok(())
    }

    /// Executes action `name` and moves the world on.
    pub fn step_action(&mut self, name: &str) -> Result<ActionOutcome, SimError> {
        let (index, _) = Action::by_name(name)?;
        Ok(self.run(index))
    }

    fn run(&mut self, index: usize) -> ActionOutcome {
        self.judge(&ACTIONS[index], free_space_motion(index))
    }

    /// Runs `action` and judges it against its free-space `(displacement, heading change)`.
    fn judge(
        &mut self,
        action: &Action,
        (expected_displacement_m, expected_heading_change_rad): (f64, f64),
    ) -> ActionOutcome {
        let start_yaw = self.state.robot_pose().2;
        let (displacement_m, contacts, final_pose) = self.simulate(action);
        let heading_change_rad = wrap_angle_rad(final_pose.yaw - start_yaw);
        let moved = displacement_m >= SUCCESS_FRACTION * expected_displacement_m;
        // Only a sharp turn is also judged by its heading: its 0.1-0.2 m of displacement could be
        // had by being shoved aside, an arc's 0.8 m only by driving its path (the paper's rule).
        let turned = !action.is_sharp_turn()
            || heading_change_rad * expected_heading_change_rad.signum()
                >= SUCCESS_FRACTION * expected_heading_change_rad.abs();
        ActionOutcome {
            action: action.name,
            success: moved && turned,
            displacement_m,
            expected_displacement_m,
            heading_change_rad,
            expected_heading_change_rad,
            contacts,
            final_pose,
        }
    }

    /// Drives `action` for its whole duration: (displacement, objects touched, end pose).
    ///
    /// No early stop: neither a stall nor being clear of every object makes the outcome
    /// certain, since a pushed object can come to rest against another and stop the robot
    /// later, and a stalled robot can still slide off a corner; the full 2 s is always run.
    fn simulate(&mut self, action: &Action) -> (f64, Vec<usize>, RobotPose) {
        let start = self.state.robot_pose();
        let robot_collider = self.state.sets.bodies[self.state.robot].colliders()[0];
        let mut touched = BTreeSet::new();
        // A fresh pipeline and CCD solver per action: they are workspaces, not state.
        let (mut pipeline, mut ccd) = (PhysicsPipeline::new(), CCDSolver::new());
        for _ in 0..action_steps() {
            self.state.drive_step(&mut pipeline, &mut ccd, action.speed_m_s() as f32, action.yaw_rate_rad_s() as f32);
            for pair in self.state.sets.narrow_phase.contact_pairs_with(robot_collider) {
                if !pair.has_any_active_contact() {
                    continue;
                }
                let other = if pair.collider1 == robot_collider { pair.collider2 } else { pair.collider1 };
                let parent = self.state.sets.colliders.get(other).and_then(|c| c.parent());
                if let Some(i) = parent.and_then(|p| self.state.objects.iter().position(|&h| h == p)) {
                    touched.insert(i);
                }
            }
        }
        let end = self.state.robot_pose();
        let displacement_m = ((end.0 - start.0).powi(2) + (end.1 - start.1).powi(2)).sqrt();
        (displacement_m, touched.into_iter().collect(), RobotPose::new(end.0, end.1, end.2))
    }
}

/// Whether `object` interpenetrates the robot's body standing at the origin facing +x.
pub(crate) fn overlaps_robot_at_origin(object: &SceneObject) -> bool {
    let half = ROBOT_SIZE_M.map(|v| 0.5 * v);
    let reach = object.shape.bounding_radius_m() + (half[0] * half[0] + half[1] * half[1] + half[2] * half[2]).sqrt();
    if object.x * object.x + object.y * object.y > reach * reach {
        return false;
    }
    let robot_shape = Cuboid::new(VectorF64::new(half[0], half[1], half[2]));
    let robot_pose = PoseF64::from_translation(VectorF64::new(0.0, 0.0, half[2]));
    let shape = object.parry_shape();
    matches!(
        query::contact(&robot_pose, &robot_shape, &object.parry_pose(), &*shape, 0.0),
        Ok(Some(contact)) if contact.dist < 0.0
    )
}

/// Whether `object` interpenetrates the robot's body standing at `pose`.
pub(crate) fn overlaps_robot_at(object: &SceneObject, pose: RobotPose) -> bool {
    let (sin, cos) = pose.yaw.sin_cos();
    let (dx, dy) = (object.x - pose.x, object.y - pose.y);
    let in_robot_frame =
        SceneObject { x: cos * dx + sin * dy, y: -sin * dx + cos * dy, yaw: object.yaw - pose.yaw, ..object.clone() };
    overlaps_robot_at_origin(&in_robot_frame)
}

/// `angle` wrapped to (-pi, pi].
fn wrap_angle_rad(angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let wrapped = angle - tau * (angle / tau).round();
    if wrapped <= -std::f64::consts::PI {
        wrapped + tau
    } else {
        wrapped
    }
}

/// The (displacement, heading change) action `index` achieves in an empty world from the
/// origin facing +x, computed once per process.
fn free_space_motion(index: usize) -> (f64, f64) {
    static CACHE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    CACHE.get_or_init(|| {
        ACTIONS
            .iter()
            .map(|action| {
                let mut world = TraversabilityWorld { state: PhysicsState::new(&[], (0.0, 0.0, 0.0)), placed: vec![] };
                let (displacement_m, _, end) = world.simulate(action);
                (displacement_m, end.yaw)
            })
            .collect()
    })[index]
}
