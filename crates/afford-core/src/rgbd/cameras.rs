//! [`KinectCamera`] (depth + colour, with the sensor's depth effects) and [`ColorCamera`]
//! (colour, exact depth).

use super::effects::KinectEffects;
use super::frame::RgbdFrame;
use super::intrinsics::Intrinsics;
use super::pose::CameraPose;
use super::previous::{exact_frame_previous, kinect_frame_previous};
use super::render::{exact_frame, kinect_frame, render_exact, RenderOptions};
use crate::error::CoreError;
use crate::scene::Scene;

/// The Kinect of seed 002: a 640 x 480 depth + colour camera ([`Intrinsics::KINECT`]) whose
/// depth carries [`KinectEffects`] (the colour image shares the depth camera's intrinsics and
/// pose: a registered RGB-D frame, as OpenNI delivers it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinectCamera {
    intrinsics: Intrinsics,
    effects: KinectEffects,
}

impl Default for KinectCamera {
    fn default() -> Self {
        KinectCamera { intrinsics: Intrinsics::KINECT, effects: KinectEffects::default() }
    }
}

impl KinectCamera {
    /// A validated camera.
    pub fn new(intrinsics: Intrinsics, effects: KinectEffects) -> Result<Self, CoreError> {
        intrinsics.validate()?;
        effects.validate()?;
        Ok(KinectCamera { intrinsics, effects })
    }

    /// The intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// The depth effects.
    pub fn effects(&self) -> &KinectEffects {
        &self.effects
    }

    /// Renders `scene` (and the floor z = 0) from `pose`; the effects draw from
    /// `options.seed`. Bit-identical for the same inputs at any rayon thread count.
    pub fn render(&self, scene: &Scene, pose: &CameraPose, options: &RenderOptions) -> Result<RgbdFrame, CoreError> {
        let e = &self.effects;
        let black = (e.black_dropout > 0.0).then_some(e.black_albedo);
        let exact = render_exact(&self.intrinsics, pose, scene, options, e.needs_normals(), black)?;
        Ok(kinect_frame(&self.intrinsics, pose, exact, &self.effects, options.seed))
    }

    /// [`KinectCamera::render`] as it was before its effects pass worked in place, quantised
    /// by look-up and skipped the luminance of scenes with no black surface: the twin the
    /// bit-for-bit test and the bench compare it with. Not for use.
    #[doc(hidden)]
    pub fn render_previous(
        &self,
        scene: &Scene,
        pose: &CameraPose,
        options: &RenderOptions,
    ) -> Result<RgbdFrame, CoreError> {
        let e = &self.effects;
        // Infinity: every surface "may be black", so the luminance is always filled, as then.
        let black = (e.black_dropout > 0.0).then_some(f64::INFINITY);
        let exact = render_exact(&self.intrinsics, pose, scene, options, e.needs_normals(), black)?;
        Ok(kinect_frame_previous(&self.intrinsics, pose, exact, &self.effects, options.seed))
    }
}

/// The HD colour camera of seed 002 ([`Intrinsics::COLOR`], 1280 x 960). Its frame has exact
/// depth wherever a ray hits (a rendering by-product, no sensor model: seed 002 takes depth
/// from the Kinect only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorCamera {
    intrinsics: Intrinsics,
}

impl Default for ColorCamera {
    fn default() -> Self {
        ColorCamera { intrinsics: Intrinsics::COLOR }
    }
}

impl ColorCamera {
    /// A validated camera.
    pub fn new(intrinsics: Intrinsics) -> Result<Self, CoreError> {
        intrinsics.validate()?;
        Ok(ColorCamera { intrinsics })
    }

    /// The intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// Renders `scene` (and the floor) from `pose`.
    pub fn render(&self, scene: &Scene, pose: &CameraPose, options: &RenderOptions) -> Result<RgbdFrame, CoreError> {
        let exact = render_exact(&self.intrinsics, pose, scene, options, false, None)?;
        Ok(exact_frame(&self.intrinsics, pose, exact))
    }

    /// [`ColorCamera::render`] as it was before its frame reused the exact depth buffer: the
    /// twin of the bit-for-bit test. Not for use.
    #[doc(hidden)]
    pub fn render_previous(
        &self,
        scene: &Scene,
        pose: &CameraPose,
        options: &RenderOptions,
    ) -> Result<RgbdFrame, CoreError> {
        let exact = render_exact(&self.intrinsics, pose, scene, options, false, None)?;
        Ok(exact_frame_previous(&self.intrinsics, pose, exact))
    }
}
