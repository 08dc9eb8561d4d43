//! The JSON Schema of a design document, generated from the Rust types ([`schemars`]): each
//! field's description is its doc comment, so the schema, the docs and the code cannot drift apart.
//! Served at `/api/schemas/design.json` and printed by `tolplan design --schema`; a test checks that
//! every field has a description and that the reference and example designs validate.

use super::{RocketDesign, reference_design};

/// The address the service serves the schema at (its `$id`).
pub const DESIGN_SCHEMA_PATH: &str = "/api/schemas/design.json";

/// The design's JSON Schema (draft 2020-12), with the reference design as its example.
pub fn design_schema() -> serde_json::Value {
    let mut schema = serde_json::to_value(schemars::schema_for!(RocketDesign)).expect("a schema serialises");
    let object = schema.as_object_mut().expect("a schema is an object");
    object.insert("$id".into(), DESIGN_SCHEMA_PATH.into());
    object.insert(
        "description".into(),
        "A rocket design for tolplan: its parts as solids along the body axis (stations in metres aft of the nose tip), \
         its controlled characteristics, motor, aerodynamics (tables against Mach, or from its outer geometry) and launcher. \
         Field reference: docs/design-format.md."
            .into(),
    );
    object.insert("examples".into(), serde_json::json!([reference_design()]));
    describe_solid_kinds(&mut schema);
    unwrap_lines(&mut schema);
    schema
}

/// Doc comments are wrapped at the source's width; a description reads as one paragraph (a blank
/// line stays a paragraph break).
fn unwrap_lines(node: &mut serde_json::Value) {
    match node {
        serde_json::Value::Object(map) => {
            for (key, value) in map.iter_mut() {
                if let (true, serde_json::Value::String(text)) = (key == "description", &mut *value) {
                    *text = text.split("\n\n").map(|p| p.replace('\n', " ")).collect::<Vec<_>>().join("\n\n");
                } else {
                    unwrap_lines(value);
                }
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(unwrap_lines),
        _ => {}
    }
}

/// A solid's `kind` is serde's tag, not a Rust field, so it has no doc comment of its own: it is
/// given its variant's.
fn describe_solid_kinds(schema: &mut serde_json::Value) {
    let Some(variants) = schema.pointer_mut("/$defs/Solid/oneOf").and_then(|v| v.as_array_mut()) else { return };
    for variant in variants {
        let what = variant.get("description").and_then(|d| d.as_str()).unwrap_or("The kind of solid.").to_owned();
        if let Some(kind) = variant.pointer_mut("/properties/kind").and_then(|k| k.as_object_mut()) {
            kind.insert("description".into(), format!("The kind of solid: {what}").into());
        }
    }
}
