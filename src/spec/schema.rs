//! The job spec's JSON Schema (2020-12, the dialect of OpenAPI 3.1), generated with
//! schemars from the serde types of this module, so that api/openapi.yaml cannot drift
//! from what [`super::parse`] accepts: required fields, enums, defaults, and
//! `additionalProperties: false` where serde denies unknown fields come from the derive;
//! the numeric ranges that [`super::validate`] enforces come from the `bounded(...)`
//! attributes on the fields, which a test (tests/spec_schema.rs) checks against
//! `validate` at each bound and just past it.

use schemars::generate::SchemaSettings;
use schemars::Schema;
use serde_json::{json, Map, Value};

/// One numeric bound of a field (or of each item of an array field).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Bound {
    /// `exclusiveMinimum`
    Gt(f64),
    /// `minimum`
    Ge(f64),
    /// `exclusiveMaximum`
    Lt(f64),
    /// `maximum`
    Le(f64),
}

/// A schemars transform that puts `bounds` on a number or integer schema, or on the items
/// of an array schema (recursively: `[[f64; 3]; 2]` bounds every number).
pub(crate) fn bounded<const N: usize>(bounds: [Bound; N]) -> impl FnMut(&mut Schema) {
    move |s: &mut Schema| {
        if let Some(o) = s.as_object_mut() {
            apply(o, &bounds);
        }
    }
}

fn has_type(o: &Map<String, Value>, t: &str) -> bool {
    match o.get("type") {
        Some(Value::String(s)) => s == t,
        Some(Value::Array(a)) => a.iter().any(|v| v == t),
        _ => false,
    }
}

fn apply(o: &mut Map<String, Value>, bounds: &[Bound]) {
    if has_type(o, "array") {
        if let Some(Value::Object(items)) = o.get_mut("items") {
            apply(items, bounds);
        }
        return;
    }
    let integer = has_type(o, "integer");
    for b in bounds {
        let (key, v) = match *b {
            Bound::Gt(v) => ("exclusiveMinimum", v),
            Bound::Ge(v) => ("minimum", v),
            Bound::Lt(v) => ("exclusiveMaximum", v),
            Bound::Le(v) => ("maximum", v),
        };
        // integer bounds as JSON integers (the bounds given are whole numbers)
        let value = if integer && v.fract() == 0.0 && v.abs() < 9.0e15 {
            json!(v as i64)
        } else {
            json!(v)
        };
        o.insert(key.to_string(), value);
    }
}

/// Where the schemas go in the OpenAPI document, and so what their `$ref`s say.
pub const SCHEMAS_PATH: &str = "/components/schemas";

/// The schemas of the job spec: `JobSpec` and every type it uses, by name, with `$ref`s
/// into `#/components/schemas/`.
pub fn job_spec_schemas() -> Map<String, Value> {
    let settings = SchemaSettings::draft2020_12().with(|s| {
        s.definitions_path = SCHEMAS_PATH.into();
        s.meta_schema = None;
    });
    let mut generator = settings.into_generator();
    let _root_ref = generator.subschema_for::<super::JobSpec>();
    let mut defs = generator.take_definitions(true);
    for v in defs.values_mut() {
        tidy(v);
    }
    defs
}

/// Drops schemars' `format` annotations of Rust's number types (`double`, `uint32`: not
/// OpenAPI formats) after turning an unsigned integer's width into its `maximum`, which
/// serde enforces (a `u32` field refuses 2³²); drops the bounds of a field with a `const`
/// (they say nothing more); joins a doc comment's wrapped lines in a description
/// (paragraphs stay apart).
fn tidy(v: &mut Value) {
    match v {
        Value::Object(o) => {
            if let Some(Value::String(d)) = o.get_mut("description") {
                *d = d
                    .split("\n\n")
                    .map(|p| p.split('\n').map(str::trim).collect::<Vec<_>>().join(" "))
                    .collect::<Vec<_>>()
                    .join("\n\n");
            }
            if let Some(Value::String(f)) = o.get("format") {
                let max = match f.as_str() {
                    "uint32" => Some(json!(u32::MAX)),
                    "uint64" => Some(json!(u64::MAX)),
                    _ => None,
                };
                if matches!(f.as_str(), "double" | "uint32" | "uint64") {
                    o.remove("format");
                }
                if let Some(m) = max {
                    o.entry("maximum").or_insert(m);
                }
            }
            if o.contains_key("const") {
                for k in ["minimum", "maximum"] {
                    o.remove(k);
                }
            }
            for x in o.values_mut() {
                tidy(x);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(tidy),
        _ => {}
    }
}

/// A schemars transform for a `[first, second]` pair (`[f64; 2]`): each element its own
/// bounds, as `prefixItems`.
pub(crate) fn pair<const N: usize, const M: usize>(
    first: [Bound; N],
    second: [Bound; M],
) -> impl FnMut(&mut Schema) {
    move |s: &mut Schema| {
        if let Some(o) = s.as_object_mut() {
            to_pair(o, &first, &second);
        }
    }
}

/// A schemars transform for a list of `[wavelength_nm, value]` points (`Vec<[f64; 2]>`):
/// bounds on the value, and the fewest points the list needs.
pub(crate) fn points<const M: usize>(
    min_points: u64,
    value: [Bound; M],
) -> impl FnMut(&mut Schema) {
    move |s: &mut Schema| {
        if let Some(o) = s.as_object_mut() {
            o.insert("minItems".into(), json!(min_points));
            if let Some(Value::Object(item)) = o.get_mut("items") {
                to_pair(item, &[], &value);
            }
        }
    }
}

fn to_pair(o: &mut Map<String, Value>, first: &[Bound], second: &[Bound]) {
    let Some(Value::Object(element)) = o.remove("items") else {
        return;
    };
    let (mut a, mut b) = (element.clone(), element);
    apply(&mut a, first);
    apply(&mut b, second);
    o.insert("prefixItems".into(), json!([a, b]));
    o.insert("items".into(), json!(false));
}
