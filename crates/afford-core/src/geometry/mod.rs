//! The analytic ray core every sensor casts through: rays in the world frame, from any origin in
//! any direction, against every scene primitive in its pose, with a parry reference path it must
//! equal (within 1e-4 m on `t`, 1e-6 on normals away from edges; tested on 1,000 random scenes).
//!
//! [`CastScene::new`] poses every primitive part of a [`crate::scene::Scene`] once
//! ([`CastScene::parts`]: object index, world bounding sphere, appearance); [`CastScene::cast`]
//! returns the nearest [`RayHit`] (distance, world normal facing the ray, hit point in the part's
//! own frame for textures, object and part), [`CastScene::cast_part`] one part's, and the
//! `_reference` twins the same through parry. Casts are solid: an origin inside a part hits it at
//! `t = 0`. The ground plane is not a part; [`ground_t`] casts it.

mod cast_scene;
mod primitive;
mod reference;
#[cfg(test)]
mod tests;

pub(crate) use self::cast_scene::object_parts;
pub use self::cast_scene::{ground_t, CastPart, CastScene, RayHit};
pub use self::primitive::Primitive;
