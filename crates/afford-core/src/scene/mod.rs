//! The scene: primitives resting on flat ground (z = 0).
//!
//! Conventions (DESIGN.md): a sphere's centre is at z = r, a box's at z = h/2, an upright
//! cylinder's at z = length/2, a lying cylinder's at z = r with its axis horizontal along
//! `yaw` (yaw = 0: axis along x).

mod appearance;
mod json;
mod object;
#[allow(clippy::module_inception)] // one file per type, named after it (rapier style)
mod scene;
mod shape;

pub use self::appearance::{Appearance, Axis, Texture, DEFAULT_COLOR, MAX_TEXTURE_SCALE_M};
pub use self::json::{scene_from_json, scene_to_json, SceneDocument, SCENE_SCHEMA};
pub use self::object::{SceneObject, MAX_BASE_HEIGHT_M, MAX_COORDINATE_M, MAX_SIZE_M};
pub use self::scene::Scene;
pub use self::shape::Shape;
