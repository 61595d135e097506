//! The scene: primitives resting on flat ground (z = 0) or on supports, for every world.
//!
//! Conventions (DESIGN.md): a sphere's centre is at z = r, a box's at z = h/2, an upright
//! cylinder's at z = length/2, a lying cylinder's at z = r with its axis horizontal along
//! `yaw` (yaw = 0: axis along x). Capsules are placed like cylinders, an ellipsoid rests on its
//! c pole, hollow cylinders and frusta stand upright with their centre at height/2. All of these
//! are above the object's base height [`SceneObject::z`] (0: the ground; a table top's height
//! on a table). A [`Shape::Compound`] is rigid parts with one object index, each part placed in
//! the compound's frame and optionally tilted (pitch, roll); static scenery (tables, shelves,
//! walls) is built from the same shapes with [`SceneObject::fixed`]. Every object and part has
//! an [`Appearance`]: a colour and a seeded procedural [`Texture`], evaluated by
//! [`Appearance::albedo_rgb`] at a point of the part's own frame.

mod appearance;
mod json;
mod object;
#[allow(clippy::module_inception)] // one file per type, named after it (rapier style)
mod scene;
mod shape;

pub(crate) use self::appearance::NoiseCell;
pub use self::appearance::{Appearance, Axis, Texture, DEFAULT_COLOR, MAX_TEXTURE_SCALE_M};
pub use self::json::{scene_from_json, scene_to_json, SceneDocument, SCENE_SCHEMA};
pub use self::object::{SceneObject, MAX_BASE_HEIGHT_M, MAX_COORDINATE_M, MAX_SIZE_M};
pub use self::scene::Scene;
pub use self::shape::Shape;
