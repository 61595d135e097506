//! The scene JSON format (schema 2), documented in the README's "Scene files" section:
//!
//! ```json
//! {"schema": 2, "description": "...", "objects": [
//!   {"kind": "box", "size": [lx, ly, lz], "x": .., "y": .., "yaw": ..},
//!   {"kind": "sphere", "radius": .., "x": .., "y": ..},
//!   {"kind": "upright_cylinder", "radius": .., "length": .., "x": .., "y": .., "yaw": ..},
//!   {"kind": "lying_cylinder", "radius": .., "length": .., "x": .., "y": .., "yaw": ..}]}
//! ```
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

use super::{Appearance, Scene, SceneObject, Shape, Texture, DEFAULT_COLOR};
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
const BOX_KEYS: [&str; 2] = ["kind", "size"];
const SPHERE_KEYS: [&str; 2] = ["kind", "radius"];
const CYLINDER_KEYS: [&str; 3] = ["kind", "radius", "length"];
const OLD_CYLINDER_KEYS: [&str; 4] = ["kind", "radius", "length", "lying"];
const KINDS: &str = "\"box\", \"sphere\", \"upright_cylinder\" or \"lying_cylinder\"";

/// A parsed scene file: the validated scene and its free-text description.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneDocument {
    /// The validated scene.
    pub scene: Scene,
    /// The `description` field ("" when absent).
    pub description: String,
}

#[derive(Serialize)]
struct ObjectRecord {
    #[serde(flatten)]
    shape: Shape,
    x: f64,
    y: f64,
    #[serde(skip_serializing_if = "is_zero")]
    z: f64,
    #[serde(skip_serializing_if = "is_zero")]
    yaw: f64,
    #[serde(skip_serializing_if = "is_false")]
    fixed: bool,
    #[serde(skip_serializing_if = "is_default_color")]
    color: [f64; 3],
    #[serde(skip_serializing_if = "is_uniform")]
    texture: Texture,
    #[serde(skip_serializing_if = "is_zero_seed")]
    seed: u64,
}

impl ObjectRecord {
    fn new(o: &SceneObject) -> Self {
        ObjectRecord {
            shape: o.shape,
            x: o.x,
            y: o.y,
            z: o.z,
            yaw: o.yaw,
            fixed: o.fixed,
            color: o.appearance.color,
            texture: o.appearance.texture,
            seed: o.appearance.seed,
        }
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn is_default_color(c: &[f64; 3]) -> bool {
    *c == DEFAULT_COLOR
}

fn is_uniform(t: &Texture) -> bool {
    *t == Texture::Uniform
}

fn is_zero_seed(s: &u64) -> bool {
    *s == 0
}

/// Whether a scene needs schema 3 (anything schema 2 could not say).
fn needs_schema_3(scene: &Scene) -> bool {
    scene.objects().iter().any(|o| o.z != 0.0 || o.fixed || o.appearance != Appearance::default())
}

#[derive(Serialize)]
struct SceneRecordOut {
    objects: Vec<ObjectRecord>,
}

#[derive(Serialize)]
struct DocumentOut<'a> {
    schema: u64,
    #[serde(skip_serializing_if = "str::is_empty")]
    description: &'a str,
    objects: Vec<ObjectRecord>,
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
                    Value::Number(n) => n.as_f64().ok_or_else(|| parse_error(format!("{at}.{field}.{c} = {n} is out of range")))?,
                    v => return Err(parse_error(format!("{at}.{field}.{c} must be a number, got {}", describe(v)))),
                };
            }
            Ok(Some(out))
        }
        Some(v) => Err(parse_error(format!("{at}.{field} must be a list of 3 numbers [r, g, b] in [0, 1], got {}", describe(v)))),
    }
}

/// The appearance keys of an object or part (schema 3); defaults where absent.
fn appearance(record: &Map<String, Value>, at: &str) -> Result<Appearance, CoreError> {
    let mut out = Appearance::default();
    if let Some(c) = color(record, at, "color")? {
        out.color = c;
    }
    if let Some(v) = record.get("texture") {
        out.texture = serde_json::from_value(v.clone())
            .map_err(|e| parse_error(format!("{at}.texture: {e} (kinds: uniform, stripes, checker, noise, label_band)")))?;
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

fn object_from_value(i: usize, value: &Value) -> Result<SceneObject, CoreError> {
    let at = format!("objects[{i}]");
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
    let shape = match kind {
        "box" => {
            check_keys(record, &object_keys(&BOX_KEYS), &format!("{at} (a box)"))?;
            let size = match record.get("size") {
                Some(Value::Array(items)) if items.len() == 3 => {
                    let mut size = [0.0; 3];
                    for (axis, (slot, item)) in ["lx", "ly", "lz"].iter().zip(size.iter_mut().zip(items)) {
                        *slot = match item {
                            Value::Number(n) => n
                                .as_f64()
                                .ok_or_else(|| parse_error(format!("{at}.size.{axis} = {n} is out of range")))?,
                            v => {
                                return Err(parse_error(format!(
                                    "{at}.size.{axis} must be a number, got {}",
                                    describe(v)
                                )))
                            }
                        };
                    }
                    size
                }
                Some(v) => {
                    return Err(parse_error(format!(
                        "{at}.size must be a list of 3 numbers [lx, ly, lz], got {}",
                        match v {
                            Value::Array(items) => format!("a list of {}", items.len()),
                            other => describe(other),
                        }
                    )))
                }
                None => return Err(parse_error(format!("{at}.size is missing (expected [lx, ly, lz] in metres)"))),
            };
            Shape::Box { size }
        }
        "sphere" => {
            check_keys(record, &object_keys(&SPHERE_KEYS), &format!("{at} (a sphere)"))?;
            Shape::Sphere { radius: number(record, &at, "radius", None)? }
        }
        "upright_cylinder" | "lying_cylinder" => {
            check_keys(record, &object_keys(&CYLINDER_KEYS), &format!("{at} (a cylinder)"))?;
            Shape::Cylinder {
                radius: number(record, &at, "radius", None)?,
                length: number(record, &at, "length", None)?,
                lying: kind == "lying_cylinder",
            }
        }
        // The schema-1 spelling.
        "cylinder" => {
            check_keys(record, &object_keys(&OLD_CYLINDER_KEYS), &format!("{at} (a cylinder)"))?;
            let lying = match record.get("lying") {
                None => false,
                Some(Value::Bool(b)) => *b,
                Some(v) => return Err(parse_error(format!("{at}.lying must be true or false, got {}", describe(v)))),
            };
            Shape::Cylinder {
                radius: number(record, &at, "radius", None)?,
                length: number(record, &at, "length", None)?,
                lying,
            }
        }
        other => return Err(parse_error(format!("{at}.kind = {other:?} is not a kind (expected {KINDS})"))),
    };
    let yaw = number(record, &at, "yaw", Some(0.0))?;
    Ok(SceneObject::new(shape, number(record, &at, "x", None)?, number(record, &at, "y", None)?, yaw)
        .at_height(number(record, &at, "z", Some(0.0))?)
        .with_fixed(boolean(record, &at, "fixed")?)
        .with_appearance(appearance(record, &at)?))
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
        let objects =
            objects.iter().enumerate().map(|(i, v)| object_from_value(i, v)).collect::<Result<Vec<_>, _>>()?;
        Ok(SceneDocument { scene: Scene::new(objects)?, description })
    }

    /// The scene file's text: pretty JSON with `"schema"` (2 when the scene needs nothing newer,
    /// else 3), the description when not empty, and the objects; [`SceneDocument::from_json`]
    /// reads it back equal.
    pub fn to_json(&self) -> String {
        let schema = if needs_schema_3(&self.scene) { 3 } else { 2 };
        let doc = DocumentOut { schema, description: &self.description, objects: records(&self.scene) };
        // Serialising plain numbers and strings cannot fail.
        serde_json::to_string_pretty(&doc).unwrap_or_default()
    }
}

fn records(scene: &Scene) -> Vec<ObjectRecord> {
    scene.objects().iter().map(ObjectRecord::new).collect()
}

/// Parses and validates a scene from JSON text (see [`SceneDocument::from_json`]).
pub fn scene_from_json(text: &str) -> Result<Scene, CoreError> {
    SceneDocument::from_json(text).map(|d| d.scene)
}

/// The objects as pretty JSON `{"objects": [...]}` without the schema field: the form of the
/// datasets' `scene_json` column (the dataset's format version pins its spelling).
pub fn scene_to_json(scene: &Scene) -> String {
    let record = SceneRecordOut { objects: records(scene) };
    // Serialising plain numbers and strings cannot fail.
    serde_json::to_string_pretty(&record).unwrap_or_default()
}
