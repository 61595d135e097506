//! The scene JSON format of `standard_scene.json`: `{"objects": [{"kind": "box", "size": [..],
//! "x": .., "y": .., "yaw": ..}, {"kind": "sphere", "radius": .., "x": .., "y": ..},
//! {"kind": "upright_cylinder" or "lying_cylinder", "radius": .., "length": .., "x": .., "y": .., "yaw": ..}]}`
//! (older files may say `"kind": "cylinder"` with `"lying": bool`; see [`super::Shape`]).
//! Other top-level keys (`description`, `scanner`) are kept by the Python layer, ignored here.

use serde::{Deserialize, Serialize};

use super::{Scene, SceneObject, Shape};
use crate::error::CoreError;

#[derive(Serialize, Deserialize)]
struct ObjectRecord {
    #[serde(flatten)]
    shape: Shape,
    x: f64,
    y: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    yaw: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

#[derive(Deserialize)]
struct SceneRecord {
    objects: Vec<ObjectRecord>,
}

#[derive(Serialize)]
struct SceneRecordOut {
    objects: Vec<ObjectRecord>,
}

/// Parses and validates a scene from JSON text.
pub fn scene_from_json(text: &str) -> Result<Scene, CoreError> {
    let record: SceneRecord = serde_json::from_str(text)
        .map_err(|e| CoreError::Parse { what: "scene JSON".into(), message: e.to_string() })?;
    Scene::new(record.objects.into_iter().map(|o| SceneObject::new(o.shape, o.x, o.y, o.yaw)).collect())
}

/// Writes a scene as pretty JSON in the same format.
pub fn scene_to_json(scene: &Scene) -> String {
    let record = SceneRecordOut {
        objects: scene.objects().iter().map(|o| ObjectRecord { shape: o.shape, x: o.x, y: o.y, yaw: o.yaw }).collect(),
    };
    // Serialising plain numbers and strings cannot fail.
    serde_json::to_string_pretty(&record).unwrap_or_default()
}
