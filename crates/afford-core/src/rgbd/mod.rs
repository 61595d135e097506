//! Seed 002's RGB-D rig: a Kinect depth + colour camera and an HD colour camera, rendered
//! from any 6-DoF pose through the analytic ray core ([`crate::geometry::CastScene`]), with a
//! parry reference path it equals.
//!
//! * [`Intrinsics`]: seed 002's calibration (eq. 3.3): [`Intrinsics::KINECT`] 640 x 480 and
//!   [`Intrinsics::COLOR`] (1280 x 960, the size that fits the HD camera's centre; see there).
//! * [`CameraPose`]: position (world, m) and world-from-camera rotation, OpenCV axes (x right,
//!   y down, z forward); [`look_at`] builds one.
//! * [`KinectCamera`] renders a registered [`RgbdFrame`] (depth along the optical axis, NaN
//!   where not valid; rgb; the object index, ground truth for evaluation only) with
//!   [`KinectEffects`]: the blind zone inside 0.45 m, the far limit, depth noise growing with
//!   z^2, disparity quantisation, dropouts at depth edges and on black surfaces, each with its
//!   source, all seeded and switchable ([`KinectEffects::off`]: exact depth).
//! * [`ColorCamera`] renders the same frame with exact depth and no sensor effects.
//! * [`CameraRig`]: both on one mount (eq. 3.5, T in mm converted to m) and the projection of a
//!   Kinect pixel box into the HD image ([`CameraRig::project_box`], eqs. 3.7-3.12).
//!
//! The floor, the plane z = 0, is part of every render (`object_index` [`HIT_FLOOR`], albedo
//! [`RenderOptions::floor_albedo`]); a ray that hits nothing reads [`HIT_NOTHING`] and black.
//! Shading is Lambertian under a [`Light`], by default uniform illumination (albedo shown as
//! is); objects show their scene appearance (colour and texture, evaluated at the hit point in
//! the part's frame).
//!
//! # Paths
//! [`RenderPath::Fast`] casts each part only over the pixel rectangle its bounding sphere and
//! its local bounding box project to (the smaller), with rays `((u - cx) / fx, (v - cy) / fy, 1)`
//! turned into each part's frame incrementally (the ray parameter is the depth itself; boxes by
//! a slab test on the unnormalised ray), rayon over bands of 16 rows. Untextured surfaces take
//! their bytes from a per-frame table and noise textures keep their lattice cell between
//! pixels, with the bits of [`crate::scene::Appearance::albedo_rgb`].
//! [`RenderPath::Reference`] casts one unit ray per pixel through the core's parry twins
//! (`CastScene::cast_reference`) and the ground half-space. They agree within 1e-4 m on every
//! pixel (`tests/rgbd.rs`). Noise draws from ChaCha8 stream `v` of the seed for row `v`, so a
//! frame is bit-identical at any thread count. The Kinect's effects overwrite the exact depth
//! in place and quantise disparity by a look-up of the depth's bits (no division); the
//! luminance image is made only when some surface may read black. The effects pass before
//! those changes is kept in `previous.rs` (`KinectCamera::render_previous`, doc-hidden), which
//! the renderer equals bit for bit (`tests/rgbd.rs`).
//!
//! # Example
//! ```
//! use afford_core::rgbd::{look_at, Intrinsics, KinectCamera, KinectEffects, RenderOptions};
//! use afford_core::scene::{Scene, SceneObject, Shape};
//! let scene = Scene::new(vec![SceneObject::new(Shape::Box { size: [0.2, 0.2, 0.3] }, 1.5, 0.0, 0.0)])?;
//! let pose = look_at([0.0, 0.0, 1.0], [1.5, 0.0, 0.15], [0.0, 0.0, 1.0])?;
//! let camera = KinectCamera::new(Intrinsics::KINECT.scaled(0.25), KinectEffects::off())?;
//! let frame = camera.render(&scene, &pose, &RenderOptions::default())?;
//! assert_eq!(frame.depth_m.len(), 160 * 120);
//! assert!(frame.object_index.contains(&0));
//! # Ok::<(), afford_core::CoreError>(())
//! ```

mod cameras;
mod cast;
mod effects;
mod frame;
mod intrinsics;
mod light;
mod pose;
mod previous;
mod render;
mod rig;

pub use self::cameras::{ColorCamera, KinectCamera};
pub use self::effects::{DepthNoise, KinectEffects};
pub use self::frame::RgbdFrame;
pub use self::intrinsics::Intrinsics;
pub use self::light::{luminance, Light, FLOOR_ALBEDO};
pub use self::pose::{checked_rotation, look_at, CameraPose, MAX_POSITION_M, ROTATION_TOLERANCE};
pub use self::render::{RenderOptions, RenderPath, HIT_FLOOR, HIT_NOTHING};
pub use self::rig::{CameraRig, RIG_ROTATION, RIG_TRANSLATION_M};
