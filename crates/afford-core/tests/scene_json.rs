//! The scene JSON format (schema 3): strict keys, afford-worded errors, old files still load.

use afford_core::scene::{
    scene_from_json, scene_to_json, Appearance, SceneDocument, SceneObject, Shape, Texture, SCENE_SCHEMA,
};
use afford_core::CoreError;

fn message(text: &str) -> String {
    match SceneDocument::from_json(text) {
        Err(CoreError::Parse { message, .. }) => message,
        other => panic!("expected a parse error for {text}, got {other:?}"),
    }
}

#[test]
fn a_misspelt_key_is_refused_naming_the_key_and_the_object() {
    let m = message(
        r#"{"objects": [{"kind": "sphere", "radius": 0.1, "x": 1, "y": 0},
        {"kind": "box", "size": [0.2, 0.2, 0.2], "x": 3, "y": 0, "yaww": 1.0}]}"#,
    );
    assert!(m.starts_with("objects[1] (a box): unknown key \"yaww\""), "{m}");
    assert!(m.contains("kind, size, x, y, z, yaw, fixed, color, texture, seed"), "{m}");
    let m = message(r#"{"objects": [], "objets": []}"#);
    assert!(m.starts_with("the scene: unknown key \"objets\""), "{m}");
}

#[test]
fn a_top_level_list_says_what_a_scene_is() {
    let m = message(r#"[{"kind": "sphere", "radius": 0.1, "x": 1, "y": 0}]"#);
    assert_eq!(m, "a scene is a JSON object {\"schema\": 3, \"objects\": [...]}, got a list");
}

#[test]
fn nan_and_infinity_literals_are_named() {
    let m = message("{\"objects\": [{\"kind\": \"sphere\", \"radius\": 0.1, \"x\": NaN, \"y\": 0}]}");
    assert!(m.starts_with("NaN at line 1 column "), "{m}");
    assert!(m.ends_with("is not a JSON number: scene values must be finite numbers"), "{m}");
    let m = message("{\"objects\": [{\"kind\": \"sphere\", \"radius\": -Infinity, \"x\": 0, \"y\": 0}]}");
    assert!(m.starts_with("-Infinity at line 1"), "{m}");
}

#[test]
fn wrong_types_and_missing_fields_name_index_and_field() {
    let m = message(r#"{"objects": [{"kind": "sphere", "radius": 0.1, "x": "1.0", "y": 0}]}"#);
    assert_eq!(m, "objects[0].x must be a number, got the string \"1.0\"");
    let m = message(r#"{"objects": [{"kind": "box", "size": [0.2, 0.2], "x": 0, "y": 0}]}"#);
    assert_eq!(m, "objects[0].size must be a list of 3 numbers [lx, ly, lz], got a list of 2");
    let m = message(r#"{"objects": [{"kind": "cone", "x": 0, "y": 0}]}"#);
    assert!(m.starts_with("objects[0].kind = \"cone\" is not a kind"), "{m}");
    let m = message(r#"{"objects": [{"kind": "cylinder", "radius": 0.1, "x": 0, "y": 0}]}"#);
    assert_eq!(m, "objects[0].length is missing (expected a number)");
    let m = message(r#"{"objects": [{"kind": "cylinder", "radius": 0.1, "length": 1, "x": 0, "y": 0, "lying": 1}]}"#);
    assert_eq!(m, "objects[0].lying must be true or false, got the number 1");
    let m = message(r#"{"schema": 4, "objects": []}"#);
    assert!(m.contains("newer than this afford reads"), "{m}");
    let m = message(
        r#"{"objects": [{"kind": "upright_cylinder", "radius": 0.1, "length": 1, "x": 0, "y": 0, "lying": true}]}"#,
    );
    assert!(m.starts_with("objects[0] (a cylinder): unknown key \"lying\""), "{m}");
}

#[test]
fn value_errors_stay_value_errors() {
    match SceneDocument::from_json(r#"{"objects": [{"kind": "sphere", "radius": -1, "x": 0, "y": 0}]}"#) {
        Err(err @ CoreError::InvalidParameter { .. }) => {
            assert_eq!(err.to_string(), "invalid objects[0].radius = -1: must be in (0, 100]")
        }
        other => panic!("expected an invalid-parameter error, got {other:?}"),
    }
}

#[test]
fn old_files_without_schema_load_and_new_files_round_trip() {
    let old = r#"{"description": "old", "scanner": {"width": 720},
        "objects": [{"kind": "cylinder", "radius": 0.1, "length": 0.6, "x": 1, "y": 0.5, "yaw": 1.5, "lying": true}]}"#;
    let doc = SceneDocument::from_json(old).expect("an old file loads");
    assert_eq!(doc.description, "old");
    assert_eq!(doc.scene.objects()[0].shape, Shape::Cylinder { radius: 0.1, length: 0.6, lying: true });
    assert_eq!(doc.scene.objects()[0].yaw, 1.5);
    let text = doc.to_json();
    // Nothing schema 3 added: written as schema 2, which older versions read.
    assert!(text.contains("\"schema\": 2"), "{text}");
    assert!(text.contains("\"kind\": \"lying_cylinder\"") && !text.contains("lying\":"), "{text}");
    assert_eq!(SceneDocument::from_json(&text).expect("round trip"), doc);
    // The dataset column form has no schema and reads back equal.
    assert!(!scene_to_json(&doc.scene).contains("schema"));
    assert_eq!(scene_from_json(&scene_to_json(&doc.scene)).expect("column form"), doc.scene);
}

#[test]
fn schema_3_fields_round_trip_and_are_checked() {
    assert_eq!(SCENE_SCHEMA, 3);
    let text = r#"{"schema": 3, "objects": [
        {"kind": "box", "size": [1.2, 0.8, 0.05], "x": 1, "y": 0, "z": 0.7, "fixed": true, "color": [0.6, 0.4, 0.2]},
        {"kind": "upright_cylinder", "radius": 0.04, "length": 0.12, "x": 1, "y": 0, "z": 0.75, "seed": 4,
         "texture": {"kind": "label_band", "z_min_m": -0.03, "z_max_m": 0.03, "color": [1, 0, 0]}}]}"#;
    let doc = SceneDocument::from_json(text).expect("reads");
    let [table, can] = doc.scene.objects() else { panic!("two objects") };
    assert!(table.fixed && table.z == 0.7 && table.appearance.color == [0.6, 0.4, 0.2]);
    assert_eq!(can.appearance.seed, 4);
    assert!(matches!(can.appearance.texture, Texture::LabelBand { z_min_m, .. } if z_min_m == -0.03));
    assert_eq!(can.center_m()[2], 0.75 + 0.06);
    let out = doc.to_json();
    assert!(out.contains("\"schema\": 3"), "{out}");
    assert_eq!(SceneDocument::from_json(&out).expect("round trip"), doc);
    assert_eq!(scene_from_json(&scene_to_json(&doc.scene)).expect("column form"), doc.scene);
    let m =
        message(r#"{"objects": [{"kind": "sphere", "radius": 0.1, "x": 0, "y": 0, "texture": {"kind": "plaid"}}]}"#);
    assert!(m.starts_with("objects[0].texture: unknown variant `plaid`"), "{m}");
    let m = message(r#"{"objects": [{"kind": "sphere", "radius": 0.1, "x": 0, "y": 0, "fixed": "yes"}]}"#);
    assert_eq!(m, "objects[0].fixed must be true or false, got the string \"yes\"");
    match SceneDocument::from_json(
        r#"{"objects": [{"kind": "sphere", "radius": 0.1, "x": 0, "y": 0, "color": [0, 2, 0]}]}"#,
    ) {
        Err(err) => assert_eq!(err.to_string(), "invalid objects[0].color.g = 2: must be in [0, 1]"),
        Ok(_) => panic!("a colour out of range loads"),
    }
    let _ = (Appearance::default(), SceneObject::new(Shape::Sphere { radius: 0.1 }, 0.0, 0.0, 0.0));
}
