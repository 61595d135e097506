use parry3d_f64::query;

use super::SceneObject;
use crate::error::CoreError;

/// Penetration depth (m) above which two objects count as overlapping; touching is allowed.
const OVERLAP_TOLERANCE_M: f64 = 1e-6;

/// Every object valid, and none tilted (only a compound's parts may be).
fn validate_objects(objects: &[SceneObject]) -> Result<(), CoreError> {
    for (i, object) in objects.iter().enumerate() {
        object.validate(&format!("objects[{i}]."))?;
        for (field, v) in [("pitch", object.pitch), ("roll", object.roll)] {
            if v != 0.0 {
                return Err(CoreError::invalid(
                    format!("objects[{i}].{field}"),
                    v,
                    "only a compound's parts may be tilted: wrap the shape in a Compound",
                ));
            }
        }
    }
    Ok(())
}

/// A validated set of objects over flat ground at z = 0, resting on it or on each other.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    objects: Vec<SceneObject>,
}

impl Scene {
    /// Validates every object and rejects interpenetrating pairs.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming `objects[i].<field>`, or [`CoreError::Overlap`].
    pub fn new(objects: Vec<SceneObject>) -> Result<Self, CoreError> {
        validate_objects(&objects)?;
        let pieces: Vec<_> = objects.iter().map(SceneObject::parry_pieces).collect();
        for i in 0..objects.len() {
            for j in (i + 1)..objects.len() {
                let reach = objects[i].shape.bounding_radius_m() + objects[j].shape.bounding_radius_m();
                let (dx, dy) = (objects[i].x - objects[j].x, objects[i].y - objects[j].y);
                if dx * dx + dy * dy > reach * reach {
                    continue;
                }
                for (pose_i, shape_i) in &pieces[i] {
                    for (pose_j, shape_j) in &pieces[j] {
                        if let Ok(Some(contact)) = query::contact(pose_i, &**shape_i, pose_j, &**shape_j, 0.0) {
                            if contact.dist < -OVERLAP_TOLERANCE_M {
                                return Err(CoreError::Overlap { first: i, second: j });
                            }
                        }
                    }
                }
            }
        }
        Ok(Scene { objects })
    }

    /// Validates every object but not overlaps: for scenes read back from a physics engine,
    /// whose resting contacts interpenetrate by a few millimetres.
    pub fn from_physics(objects: Vec<SceneObject>) -> Result<Self, CoreError> {
        validate_objects(&objects)?;
        Ok(Scene { objects })
    }

    /// The objects, in the order given.
    pub fn objects(&self) -> &[SceneObject] {
        &self.objects
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// True when the scene holds no object (ground only).
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }
}
