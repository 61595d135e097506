//! The scene JSON format (schema 3; written as schema 2 when a scene needs nothing newer),
//! documented in the README's "Scene files" section:
//!
//! ```json
//! {"schema": 2, "description": "...", "objects": [
//!   {"kind": "box", "size": [lx, ly, lz], "x": .., "y": .., "yaw": ..},
//!   {"kind": "sphere", "radius": .., "x": .., "y": ..},
//!   {"kind": "upright_cylinder", "radius": .., "length": .., "x": .., "y": .., "yaw": ..},
//!   {"kind": "lying_cylinder", "radius": .., "length": .., "x": .., "y": .., "yaw": ..},
//!   {"kind": "hollow_cylinder", "outer_radius": .., "height": .., "wall_thickness": ..,
//!    "bottom_thickness": .., "x": .., "y": .., "z": 0.75, "color": [r, g, b],
//!    "texture": {"kind": "label_band", "z_min_m": .., "z_max_m": .., "color": [..]}, "seed": 3},
//!   {"kind": "compound", "x": .., "y": .., "z": .., "yaw": .., "fixed": true, "parts": [
//!     {"kind": "box", "size": [..], "x": .., "y": .., "z": .., "pitch": .., "roll": ..}]}]}
//! ```
//!
//! Schema 3 added `z`, `fixed`, `color`, `texture`, `seed` on objects (the last three and
//! `pitch` / `roll` on parts; a part is never `fixed` and a compound has no appearance of its
//! own) and the kinds `ellipsoid`, `upright_capsule`, `lying_capsule`, `hollow_cylinder`,
//! `frustum`, `compound`.
//!
//! The kinds are afford's object kinds everywhere (`--kinds`, `config.toml`, results). Schema 1
//! (and files without a `schema`, written before it existed) spelled both cylinders
//! `{"kind": "cylinder", ..., "lying": false | true}`; that form still reads, in any schema.
//! `schema` is optional (the `scene_json` column of the datasets, whose own format version pins
//! it, has none); `description` is free text; `scanner` is an optional object recording the
//! scanner geometry a scene was made for (the shipped `standard_scene.json` has one); afford does
//! not interpret it. `yaw` defaults to 0 and `lying` to false. Every other key, at the top level
//! or in an object, is refused.
//!
//! Reading goes through `serde_json::Value` and a walk that names the object index and the
//! field of every mistake; serde's own messages ("invalid type: map, expected a sequence at line
//! 1 column 1") do not say which object or what a scene is.

use serde::Serialize;
use serde_json::{Map, Value};

use super::{Appearance, Scene, SceneObject, Shape};
use crate::error::CoreError;

/// The newest scene-file schema this version reads (1: cylinders spelled `"cylinder"` +
/// `"lying"`; 2: `"upright_cylinder"` / `"lying_cylinder"`; 3: adds base heights, fixed objects
/// and appearances). Files are written in schema 2 when the scene needs nothing newer, so older
/// afford versions still read them.
pub const SCENE_SCHEMA: u64 = 3;

const TOP_KEYS: [&str; 4] = ["schema", "description", "scanner", "objects"];
/// Keys every object may have besides its kind's own (schema 3 added all but x, y, yaw).
/// A sphere's yaw is allowed: scenes read back from physics record a rolled sphere's heading.
const COMMON_KEYS: [&str; 8] = ["x", "y", "z", "yaw", "fixed", "color", "texture", "seed"];
/// Keys of a compound's part besides its kind's own: no `fixed` (the compound's), a tilt.
const PART_KEYS: [&str; 9] = ["x", "y", "z", "yaw", "pitch", "roll", "color", "texture", "seed"];
const COMPOUND_KEYS: [&str; 7] = ["kind", "parts", "x", "y", "z", "yaw", "fixed"];
const ELLIPSOID_KEYS: [&str; 2] = ["kind", "semi_axes"];
const HOLLOW_KEYS: [&str; 5] = ["kind", "outer_radius", "height", "wall_thickness", "bottom_thickness"];
const FRUSTUM_KEYS: [&str; 4] = ["kind", "bottom_radius", "top_radius", "height"];
const BOX_KEYS: [&str; 2] = ["kind", "size"];
const SPHERE_KEYS: [&str; 2] = ["kind", "radius"];
const CYLINDER_KEYS: [&str; 3] = ["kind", "radius", "length"];
const OLD_CYLINDER_KEYS: [&str; 4] = ["kind", "radius", "length", "lying"];
const KINDS: &str = "\"box\", \"sphere\", \"upright_cylinder\", \"lying_cylinder\", \"ellipsoid\", \"upright_capsule\", \"lying_capsule\", \"hollow_cylinder\", \"frustum\" or \"compound\"";

/// A parsed scene file: the validated scene and its free-text description.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneDocument {
    /// The validated scene.
    pub scene: Scene,
    /// The `description` field ("" when absent).
    pub description: String,
}

/// Whether a scene needs schema 3 (anything schema 2 could not say).
fn needs_schema_3(scene: &Scene) -> bool {
    scene
        .objects()
        .iter()
        .any(|o| o.z != 0.0 || o.fixed || o.appearance != Appearance::default() || !o.shape.is_classic())
}

#[derive(Serialize)]
struct SceneRecordOut<'a> {
    objects: &'a [SceneObject],
}

#[derive(Serialize)]
struct DocumentOut<'a> {
    schema: u64,
    #[serde(skip_serializing_if = "str::is_empty")]
    description: &'a str,
    objects: &'a [SceneObject],
}

fn parse_error(message: impl Into<String>) -> CoreError {
    CoreError::Parse { what: "scene JSON".into(), message: message.into() }
}

/// What kind of JSON value `v` is, in words.
fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("the boolean {b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) => format!("the string {s:?}"),
        Value::Array(_) => "a list".into(),
        Value::Object(_) => "an object".into(),
    }
}

/// serde_json's syntax errors, in afford's words where a common mistake is behind them.
fn syntax_error(text: &str, e: &serde_json::Error) -> CoreError {
    let (line, column) = (e.line(), e.column());
    // serde_json reports the column of the offending character (1-based) on its line; after a
    // minus sign that is the character following it.
    let (before, rest) = text
        .lines()
        .nth(line.saturating_sub(1))
        .and_then(|l| l.char_indices().nth(column.saturating_sub(1)).map(|(i, _)| (&l[..i], &l[i..])))
        .unwrap_or(("", ""));
    for literal in ["NaN", "Infinity", "nan", "inf"] {
        if rest.starts_with(literal) {
            let sign = if before.ends_with('-') { "-" } else { "" };
            return parse_error(format!(
                "{sign}{literal} at line {line} column {column} is not a JSON number: scene values must be finite numbers"
            ));
        }
    }
    parse_error(format!("not valid JSON: {e}"))
}

fn check_keys(record: &Map<String, Value>, allowed: &[&str], what: &str) -> Result<(), CoreError> {
    match record.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(key) => Err(parse_error(format!("{what}: unknown key {key:?} (expected one of: {})", allowed.join(", ")))),
        None => Ok(()),
    }
}

/// A kind's keys followed by the common ones.
fn object_keys(kind_keys: &[&'static str]) -> Vec<&'static str> {
    kind_keys.iter().chain(COMMON_KEYS.iter()).copied().collect()
}

fn color(record: &Map<String, Value>, at: &str, field: &str) -> Result<Option<[f64; 3]>, CoreError> {
    match record.get(field) {
        None => Ok(None),
        Some(Value::Array(items)) if items.len() == 3 => {
            let mut out = [0.0; 3];
            for (c, (slot, item)) in ["r", "g", "b"].iter().zip(out.iter_mut().zip(items)) {
                *slot = match item {
                    Value::Number(n) => {
                        n.as_f64().ok_or_else(|| parse_error(format!("{at}.{field}.{c} = {n} is out of range")))?
                    }
                    v => return Err(parse_error(format!("{at}.{field}.{c} must be a number, got {}", describe(v)))),
                };
            }
            Ok(Some(out))
        }
        Some(v) => Err(parse_error(format!(
            "{at}.{field} must be a list of 3 numbers [r, g, b] in [0, 1], got {}",
            describe(v)
        ))),
    }
}

/// The appearance keys of an object or part (schema 3); defaults where absent.
fn appearance(record: &Map<String, Value>, at: &str) -> Result<Appearance, CoreError> {
    let mut out = Appearance::default();
    if let Some(c) = color(record, at, "color")? {
        out.color = c;
    }
    if let Some(v) = record.get("texture") {
        out.texture = serde_json::from_value(v.clone()).map_err(|e| {
            parse_error(format!("{at}.texture: {e} (kinds: uniform, stripes, checker, noise, label_band)"))
        })?;
    }
    match record.get("seed") {
        None => {}
        Some(Value::Number(n)) if n.as_u64().is_some() => out.seed = n.as_u64().unwrap_or_default(),
        Some(v) => return Err(parse_error(format!("{at}.seed must be a non-negative integer, got {}", describe(v)))),
    }
    Ok(out)
}

fn boolean(record: &Map<String, Value>, at: &str, field: &str) -> Result<bool, CoreError> {
    match record.get(field) {
        None => Ok(false),
        Some(Value::Bool(b)) => Ok(*b),
        Some(v) => Err(parse_error(format!("{at}.{field} must be true or false, got {}", describe(v)))),
    }
}

fn number(record: &Map<String, Value>, at: &str, field: &str, default: Option<f64>) -> Result<f64, CoreError> {
    match (record.get(field), default) {
        (None, Some(d)) => Ok(d),
        (None, None) => Err(parse_error(format!("{at}.{field} is missing (expected a number)"))),
        (Some(Value::Number(n)), _) => {
            n.as_f64().ok_or_else(|| parse_error(format!("{at}.{field} = {n} is not representable as a 64-bit float")))
        }
        (Some(v), _) => Err(parse_error(format!("{at}.{field} must be a number, got {}", describe(v)))),
    }
}

/// Three numbers `[a, b, c]` named `names` (`size`: lx, ly, lz; `semi_axes`: a, b, c).
fn triple(record: &Map<String, Value>, at: &str, field: &str, names: [&str; 3]) -> Result<[f64; 3], CoreError> {
    let spelled = format!("[{}]", names.join(", "));
    match record.get(field) {
        Some(Value::Array(items)) if items.len() == 3 => {
            let mut out = [0.0; 3];
            for (axis, (slot, item)) in names.iter().zip(out.iter_mut().zip(items)) {
                *slot = match item {
                    Value::Number(n) => {
                        n.as_f64().ok_or_else(|| parse_error(format!("{at}.{field}.{axis} = {n} is out of range")))?
                    }
                    v => return Err(parse_error(format!("{at}.{field}.{axis} must be a number, got {}", describe(v)))),
                };
            }
            Ok(out)
        }
        Some(v) => Err(parse_error(format!(
            "{at}.{field} must be a list of 3 numbers {spelled}, got {}",
            match v {
                Value::Array(items) => format!("a list of {}", items.len()),
                other => describe(other),
            }
        ))),
        None => Err(parse_error(format!("{at}.{field} is missing (expected {spelled} in metres)"))),
    }
}

/// Whether a record is a top-level object or a compound's part (which may be tilted, never fixed).
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Object,
    Part,
}

fn object_from_value(at: &str, value: &Value, role: Role) -> Result<SceneObject, CoreError> {
    let Value::Object(record) = value else {
        return Err(parse_error(format!(
            "{at} must be an object like {{\"kind\": \"sphere\", ...}}, got {}",
            describe(value)
        )));
    };
    let kind = match record.get("kind") {
        Some(Value::String(k)) => k.as_str(),
        Some(v) => return Err(parse_error(format!("{at}.kind must be a string, got {}", describe(v)))),
        None => return Err(parse_error(format!("{at}.kind is missing (expected {KINDS})"))),
    };
    let keys = |kind_keys: &[&'static str], what: &str| {
        let allowed: Vec<&str> = match role {
            Role::Object => object_keys(kind_keys),
            Role::Part => kind_keys.iter().chain(PART_KEYS.iter()).copied().collect(),
        };
        check_keys(record, &allowed, &format!("{at} ({what})"))
    };
    let num = |field: &str| number(record, at, field, None);
    let shape = match kind {
        "box" => {
            keys(&BOX_KEYS, "a box")?;
            Shape::Box { size: triple(record, at, "size", ["lx", "ly", "lz"])? }
        }
        "sphere" => {
            keys(&SPHERE_KEYS, "a sphere")?;
            Shape::Sphere { radius: num("radius")? }
        }
        "upright_cylinder" | "lying_cylinder" => {
            keys(&CYLINDER_KEYS, "a cylinder")?;
            Shape::Cylinder { radius: num("radius")?, length: num("length")?, lying: kind == "lying_cylinder" }
        }
        // The schema-1 spelling.
        "cylinder" => {
            keys(&OLD_CYLINDER_KEYS, "a cylinder")?;
            let lying = match record.get("lying") {
                None => false,
                Some(Value::Bool(b)) => *b,
                Some(v) => return Err(parse_error(format!("{at}.lying must be true or false, got {}", describe(v)))),
            };
            Shape::Cylinder { radius: num("radius")?, length: num("length")?, lying }
        }
        "ellipsoid" => {
            keys(&ELLIPSOID_KEYS, "an ellipsoid")?;
            Shape::Ellipsoid { semi_axes: triple(record, at, "semi_axes", ["a", "b", "c"])? }
        }
        "upright_capsule" | "lying_capsule" => {
            keys(&CYLINDER_KEYS, "a capsule")?;
            Shape::Capsule { radius: num("radius")?, length: num("length")?, lying: kind == "lying_capsule" }
        }
        "hollow_cylinder" => {
            keys(&HOLLOW_KEYS, "a hollow cylinder")?;
            Shape::HollowCylinder {
                outer_radius: num("outer_radius")?,
                height: num("height")?,
                wall_thickness: num("wall_thickness")?,
                bottom_thickness: num("bottom_thickness")?,
            }
        }
        "frustum" => {
            keys(&FRUSTUM_KEYS, "a frustum")?;
            Shape::Frustum {
                bottom_radius: num("bottom_radius")?,
                top_radius: num("top_radius")?,
                height: num("height")?,
            }
        }
        "compound" if role == Role::Object => {
            check_keys(record, &COMPOUND_KEYS, &format!("{at} (a compound)"))?;
            let parts = match record.get("parts") {
                Some(Value::Array(items)) => items
                    .iter()
                    .enumerate()
                    .map(|(j, v)| object_from_value(&format!("{at}.parts[{j}]"), v, Role::Part))
                    .collect::<Result<Vec<_>, _>>()?,
                Some(v) => {
                    return Err(parse_error(format!("{at}.parts must be a list of objects, got {}", describe(v))))
                }
                None => return Err(parse_error(format!("{at}.parts is missing (expected a list of parts)"))),
            };
            Shape::Compound { parts }
        }
        "compound" => return Err(parse_error(format!("{at}.kind = \"compound\": a part cannot be a compound"))),
        other => return Err(parse_error(format!("{at}.kind = {other:?} is not a kind (expected {KINDS})"))),
    };
    let yaw = number(record, at, "yaw", Some(0.0))?;
    let mut object = SceneObject::new(shape, number(record, at, "x", None)?, number(record, at, "y", None)?, yaw)
        .at_height(number(record, at, "z", Some(0.0))?)
        .with_fixed(boolean(record, at, "fixed")?)
        .with_appearance(appearance(record, at)?);
    if role == Role::Part {
        object = object.tilted(number(record, at, "pitch", Some(0.0))?, number(record, at, "roll", Some(0.0))?);
    }
    Ok(object)
}

impl SceneDocument {
    /// Parses and validates a scene file's text (schema 1 to 3, or none).
    pub fn from_json(text: &str) -> Result<Self, CoreError> {
        let value: Value = serde_json::from_str(text).map_err(|e| syntax_error(text, &e))?;
        let Value::Object(top) = value else {
            return Err(parse_error(format!(
                "a scene is a JSON object {{\"schema\": {SCENE_SCHEMA}, \"objects\": [...]}}, got {}",
                describe(&value)
            )));
        };
        check_keys(&top, &TOP_KEYS, "the scene")?;
        match top.get("schema") {
            None => {}
            Some(Value::Number(n)) if n.as_u64().is_some_and(|s| (1..=SCENE_SCHEMA).contains(&s)) => {}
            Some(Value::Number(n)) if n.as_u64().is_some_and(|s| s > SCENE_SCHEMA) => {
                return Err(parse_error(format!(
                    "schema = {n} is newer than this afford reads (schema {SCENE_SCHEMA}); upgrade afford"
                )))
            }
            Some(v) => {
                return Err(parse_error(format!("schema must be an integer 1 to {SCENE_SCHEMA}, got {}", describe(v))))
            }
        }
        let description = match top.get("description") {
            None => String::new(),
            Some(Value::String(s)) => s.clone(),
            Some(v) => return Err(parse_error(format!("description must be a string, got {}", describe(v)))),
        };
        if let Some(v) = top.get("scanner") {
            if !v.is_object() {
                return Err(parse_error(format!("scanner must be an object, got {}", describe(v))));
            }
        }
        let objects = match top.get("objects") {
            Some(Value::Array(items)) => items,
            Some(v) => return Err(parse_error(format!("objects must be a list of objects, got {}", describe(v)))),
            None => return Err(parse_error("the scene has no \"objects\" list")),
        };
        let objects = objects
            .iter()
            .enumerate()
            .map(|(i, v)| object_from_value(&format!("objects[{i}]"), v, Role::Object))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(SceneDocument { scene: Scene::new(objects)?, description })
    }

    /// The scene file's text: pretty JSON with `"schema"` (2 when the scene needs nothing newer,
    /// else 3), the description when not empty, and the objects; [`SceneDocument::from_json`]
    /// reads it back equal.
    pub fn to_json(&self) -> String {
        let schema = if needs_schema_3(&self.scene) { 3 } else { 2 };
        let doc = DocumentOut { schema, description: &self.description, objects: self.scene.objects() };
        // Serialising plain numbers and strings cannot fail.
        serde_json::to_string_pretty(&doc).unwrap_or_default()
    }
}

/// Parses and validates a scene from JSON text (see [`SceneDocument::from_json`]).
pub fn scene_from_json(text: &str) -> Result<Scene, CoreError> {
    SceneDocument::from_json(text).map(|d| d.scene)
}

/// The objects as pretty JSON `{"objects": [...]}` without the schema field: the form of the
/// datasets' `scene_json` column (the dataset's format version pins its spelling).
pub fn scene_to_json(scene: &Scene) -> String {
    let record = SceneRecordOut { objects: scene.objects() };
    // Serialising plain numbers and strings cannot fail.
    serde_json::to_string_pretty(&record).unwrap_or_default()
}
