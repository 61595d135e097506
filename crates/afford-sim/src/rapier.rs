//! The Rapier state every afford world steps: the sets and solver structures that one call of
//! `PhysicsPipeline::step` takes, in one place, so that each world only adds its bodies, its
//! forces and what it reads back.

use rapier3d::prelude::*;

/// Rapier's bodies, colliders, joints and solver state between steps. The pipeline and the CCD
/// solver are workspaces and stay with the caller, so a clone continues bit for bit like the
/// original.
#[derive(Clone)]
pub(crate) struct RapierSets {
    pub(crate) params: IntegrationParameters,
    pub(crate) islands: IslandManager,
    pub(crate) broad_phase: BroadPhaseBvh,
    pub(crate) narrow_phase: NarrowPhase,
    pub(crate) bodies: RigidBodySet,
    pub(crate) colliders: ColliderSet,
    pub(crate) impulse_joints: ImpulseJointSet,
    pub(crate) multibody_joints: MultibodyJointSet,
    pub(crate) soft_bodies: SoftBodySet,
}

impl RapierSets {
    /// `bodies` and `colliders` stepped every `dt_s` with `solver_iterations` velocity
    /// iterations; no joints.
    pub(crate) fn new(dt_s: f32, solver_iterations: usize, bodies: RigidBodySet, colliders: ColliderSet) -> Self {
        RapierSets {
            params: IntegrationParameters {
                dt: dt_s,
                num_solver_iterations: solver_iterations,
                ..IntegrationParameters::default()
            },
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
        }
    }

    /// One step under gravity `gravity_m_s2` along -z.
    pub(crate) fn step(&mut self, gravity_m_s2: f32, pipeline: &mut PhysicsPipeline, ccd: &mut CCDSolver) {
        pipeline.step(
            Vector::new(0.0, 0.0, -gravity_m_s2),
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            ccd,
            &(),
            &(),
        );
    }
}
