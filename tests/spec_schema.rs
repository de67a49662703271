//! The job spec's generated JSON Schema (`lsfm::spec::job_spec_schemas`, what
//! api/openapi.yaml's `components/schemas` hold) against the validation the server runs:
//! for every bounded number in the schema (`minimum`, `maximum`, `exclusiveMinimum`,
//! `exclusiveMaximum`, on a field, an array's items or a point's value), a job with the
//! value at the bound (or just inside an exclusive one) has no issue at that field's JSON
//! path, and one just outside is refused with an issue at exactly that path. The bounds in
//! the schema come from attributes on the spec types; the checks from src/spec/constraints.rs:
//! this test keeps the two from drifting apart.

use crate::common::minimal_job;
use lsfm::spec::{self, Limits, SpecError};
use serde_json::{json, Map, Value};

#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Index(usize),
}

/// One bounded number of the schema: where it is, the branches taken to reach it (at the
/// depth of the container that has them), its schema.
#[derive(Clone, Debug)]
struct Bounded {
    path: Vec<Seg>,
    tags: Vec<(usize, String)>,
    schema: Map<String, Value>,
}

fn spec_path(segs: &[Seg]) -> String {
    let mut s = String::new();
    for seg in segs {
        match seg {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

fn has_type(o: &Map<String, Value>, t: &str) -> bool {
    match o.get("type") {
        Some(Value::String(s)) => s == t,
        Some(Value::Array(a)) => a.iter().any(|v| v == t),
        _ => false,
    }
}

const BOUNDS: [&str; 4] = ["minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"];

/// Every bounded number under `schema`, following `$ref`s, branches, properties, maps
/// (`additionalProperties`, keyed by a built-in dye's name) and array items (each index of a
/// fixed-length array, the first of a list).
fn walk(
    defs: &Map<String, Value>,
    schema: &Value,
    path: &mut Vec<Seg>,
    tags: &mut Vec<(usize, String)>,
    out: &mut Vec<Bounded>,
) {
    let Some(o) = schema.as_object() else { return };
    if let Some(Value::String(r)) = o.get("$ref") {
        let name = r.rsplit('/').next().unwrap();
        let target = defs.get(name).unwrap_or_else(|| panic!("no schema {r}"));
        walk(defs, target, path, tags, out);
    }
    for key in ["oneOf", "anyOf"] {
        for b in o.get(key).and_then(Value::as_array).into_iter().flatten() {
            let b = resolve(defs, b);
            let Some(tag) = branch_tag(b) else { continue };
            tags.push((path.len(), tag));
            walk(defs, &Value::Object(b.clone()), path, tags, out);
            tags.pop();
        }
    }
    for (k, sub) in o
        .get("properties")
        .and_then(Value::as_object)
        .into_iter()
        .flatten()
    {
        path.push(Seg::Key(k.clone()));
        walk(defs, sub, path, tags, out);
        path.pop();
    }
    if let Some(sub @ Value::Object(_)) = o.get("additionalProperties") {
        path.push(Seg::Key("EGFP".into()));
        walk(defs, sub, path, tags, out);
        path.pop();
    }
    if has_type(o, "array") {
        if let Some(Value::Array(prefix)) = o.get("prefixItems") {
            for (i, sub) in prefix.iter().enumerate() {
                path.push(Seg::Index(i));
                walk(defs, sub, path, tags, out);
                path.pop();
            }
        } else if let Some(items) = o.get("items") {
            let n = o
                .get("maxItems")
                .and_then(Value::as_u64)
                .unwrap_or(1)
                .min(3);
            for i in 0..n as usize {
                path.push(Seg::Index(i));
                walk(defs, items, path, tags, out);
                path.pop();
            }
        }
    }
    if (has_type(o, "number") || has_type(o, "integer"))
        && BOUNDS.iter().any(|b| o.contains_key(*b))
        && !o.contains_key("const")
    {
        out.push(Bounded {
            path: path.clone(),
            tags: tags.clone(),
            schema: o.clone(),
        });
    }
}

fn resolve<'a>(defs: &'a Map<String, Value>, s: &'a Value) -> &'a Map<String, Value> {
    match s.get("$ref").and_then(Value::as_str) {
        Some(r) => defs[r.rsplit('/').next().unwrap()].as_object().unwrap(),
        None => s.as_object().unwrap(),
    }
}

/// What a branch of a `oneOf`/`anyOf` is: an internally tagged object (`type=box`), an
/// externally tagged variant (`key=bandpass_nm`), or an untagged one by its JSON type
/// (`branch=array`); `None` for a branch without numbers (a bare enum, a string).
fn branch_tag(b: &Map<String, Value>) -> Option<String> {
    let props = b.get("properties").and_then(Value::as_object);
    if let Some(t) = props
        .and_then(|p| p.get("type"))
        .and_then(|t| t.get("const"))
        .and_then(Value::as_str)
    {
        return Some(format!("type={t}"));
    }
    if let (Some(p), Some(Value::Bool(false))) = (props, b.get("additionalProperties")) {
        if p.len() == 1 {
            return Some(format!("key={}", p.keys().next().unwrap()));
        }
    }
    for t in ["array", "object", "number", "integer"] {
        if has_type(b, t) {
            return Some(format!("branch={t}"));
        }
    }
    None
}

/// The smallest valid object of each type (files are not read by validation).
fn minimal_object(t: &str) -> Value {
    let fluor = json!({ "dye": "EGFP", "concentration_uM": 1.0 });
    let mut o = match t {
        "box" => json!({ "center_um": [0, 0, 0], "size_um": [2, 2, 2] }),
        "sphere" => json!({ "center_um": [0, 0, 0], "radius_um": 1.0 }),
        "beads" => json!({ "count": 3, "radius_um": 0.2 }),
        "layer" => json!({ "z_um": 0.0, "thickness_um": 1.0 }),
        "swc" => json!({ "file": "n.swc" }),
        "mesh" => json!({ "file": "m.obj" }),
        "volume" => json!({ "file": "v.tif", "voxel_size_um": [1, 1, 1] }),
        "tissue" => json!({ "files": ["n.swc"], "dyes": ["EGFP"], "concentration_uM": 1.0 }),
        "procedural_neurons" => json!({ "count": 1, "dyes": ["EGFP"], "concentration_uM": 1.0 }),
        other => panic!("no minimal object of type {other:?}: add one to this table"),
    };
    let m = o.as_object_mut().unwrap();
    if !m.contains_key("dyes") {
        m.extend(fluor.as_object().unwrap().clone());
    }
    m.insert("type".into(), json!(t));
    o
}

/// Valid `[wavelength_nm, value]` points for every table of the spec (values within 0–1).
fn points() -> Value {
    json!([[400.0, 0.5], [700.0, 0.5]])
}

/// Makes `node` (the container at `at`) the branch `tag` says, unless it is already.
fn apply_tag(node: &mut Value, at: &str, tag: &str) {
    let (kind, what) = tag.split_once('=').unwrap();
    match kind {
        "type" if node["type"] != what => *node = minimal_object(what),
        "key" if node.get(what).is_none() => {
            let inner = match what {
                "bandpass_nm" => json!([525.0, 50.0]),
                "longpass_nm" | "shortpass_nm" => json!(500.0),
                "tabulated" => points(),
                other => panic!("{at}: no fixture for the variant {other:?}: add one"),
            };
            *node = json!({ what: inner });
        }
        "branch" => match what {
            "array" if !node.is_array() => {
                *node = if at == "stack.order" {
                    json!([0])
                } else {
                    points()
                }
            }
            "object" if !node.is_object() => {
                *node = if at.ends_with("scattering_per_um") {
                    // the power law
                    json!({ "a_per_um": 0.001, "b": 1.0 })
                } else {
                    json!({})
                };
            }
            _ => {}
        },
        _ => {}
    }
}

/// A container the minimal job lacks, by its path: an empty object unless named here.
fn fixture(at: &str, next_is_index: bool) -> Value {
    match at {
        "dyes[0]" => json!({ "name": "test-dye", "extinction_coefficient": 50000.0,
                             "quantum_yield": 0.5, "excitation": [[350, 1], [800, 1]],
                             "emission": [[350, 1], [800, 1]] }),
        _ if next_is_index => json!([]),
        _ => json!({}),
    }
}

/// What else a field needs to apply at all (cross-field rules of the validation).
fn context(job: &mut Value, field: &str) {
    match field {
        "sheet.fusion_sigma_px" => {
            job["sheet"]["from"] = json!("both");
            job["sheet"]["fusion"] = json!("contrast");
        }
        "sheet.na_outer" | "sheet.na_inner" => {
            job["sheet"] = json!({ "profile": "bessel", "na_outer": 0.4, "na_inner": 0.0 });
        }
        "channels[0].power_w" => {
            job["channels"][0]
                .as_object_mut()
                .unwrap()
                .remove("photons");
            job["exposure_s"] = json!(0.01);
        }
        "stack.count" => {
            job["stack"] = json!({ "start_um": 0.0, "step_um": 1.0 });
        }
        _ => {}
    }
}

/// The minimal job with `b`'s field set to `v`, everything on the way there created.
fn job_with(b: &Bounded, v: Value) -> Value {
    let mut job = minimal_job();
    context(&mut job, &spec_path(&b.path));
    let mut node = &mut job;
    for depth in 0..=b.path.len() {
        let at = spec_path(&b.path[..depth]);
        for (_, tag) in b.tags.iter().filter(|(d, _)| *d == depth) {
            apply_tag(node, &at, tag);
        }
        if depth == b.path.len() {
            break;
        }
        let next_is_index = matches!(b.path[depth], Seg::Index(_));
        if node.is_null() {
            *node = fixture(&at, next_is_index);
        }
        node = match &b.path[depth] {
            Seg::Key(k) => node
                .as_object_mut()
                .unwrap_or_else(|| panic!("{at} is not an object"))
                .entry(k.clone())
                .or_insert(Value::Null),
            Seg::Index(i) => {
                let a = node
                    .as_array_mut()
                    .unwrap_or_else(|| panic!("{at} is not an array"));
                if a.len() <= *i {
                    a.resize(*i + 1, Value::Null);
                }
                &mut a[*i]
            }
        };
    }
    *node = v;
    job
}

/// An integer as JSON: exactly while it fits 64 bits, else the nearest float (which no
/// integer field takes).
fn integer(x: i128) -> Value {
    u64::try_from(x)
        .map(Value::from)
        .or_else(|_| i64::try_from(x).map(Value::from))
        .unwrap_or_else(|_| json!(x as f64))
}

/// Whether `outer` is `path` or a field or element that holds it.
fn holds(outer: &str, path: &str) -> bool {
    path == outer
        || (!outer.is_empty()
            && path.starts_with(outer)
            && matches!(path.as_bytes()[outer.len()], b'.' | b'['))
}

/// The issues `spec::load` (the service's limits) finds at `path`; a job that does not
/// even parse for another field's sake is a fault of this test's fixtures. A value serde
/// refuses (past an integer's width) inside an untagged or internally tagged enum is
/// reported at the enum's path, where serde's tracking stops: an issue there counts.
fn issues_at(job: &Value, path: &str) -> Vec<String> {
    match spec::load(&job.to_string(), &Limits::service()) {
        Ok(_) => Vec::new(),
        Err(e @ SpecError::Parse { .. }) => {
            let i = e.issues();
            if i.iter().any(|i| holds(&i.path, path)) {
                i.into_iter().map(|i| i.message).collect()
            } else {
                panic!("the job for {path} does not parse: {i:?}\n{job:#}")
            }
        }
        Err(e) => e
            .issues()
            .into_iter()
            .filter(|i| i.path == path)
            .map(|i| i.message)
            .collect(),
    }
}

/// Bounds the schema states that the validation does not enforce alone, for a reason
/// the schema cannot express: (path, keyword, why).
const CROSS_FIELD: &[(&str, &str, &str)] = &[(
    "stack.order[0]",
    "maximum",
    "a section index, below the number of sections (the schema says u32)",
)];

#[test]
fn every_bound_in_the_schema_is_the_one_validation_enforces() {
    let defs = spec::job_spec_schemas();
    let root = json!({ "$ref": "#/components/schemas/JobSpec" });
    let mut found = Vec::new();
    walk(&defs, &root, &mut Vec::new(), &mut Vec::new(), &mut found);
    let mut checked = Vec::new();
    let mut wrong = Vec::new();
    for b in &found {
        let path = spec_path(&b.path);
        let is_integer = has_type(&b.schema, "integer");
        for kw in BOUNDS {
            let Some(bound) = b.schema.get(kw) else {
                continue;
            };
            if CROSS_FIELD.iter().any(|(p, k, _)| *p == path && *k == kw) {
                continue;
            }
            // (the value that must pass, the value that must fail)
            let (pass, fail) = if is_integer {
                let b = bound
                    .as_u64()
                    .map(i128::from)
                    .or(bound.as_i64().map(i128::from))
                    .unwrap_or_else(|| panic!("{path}: {kw} {bound} is not an integer"));
                let (pass, fail) = match kw {
                    "minimum" => (b, b - 1),
                    "maximum" => (b, b + 1),
                    "exclusiveMinimum" => (b + 1, b),
                    _ => (b - 1, b),
                };
                (integer(pass), integer(fail))
            } else {
                let b = bound.as_f64().unwrap();
                let step = 1e-9 * b.abs().max(1.0);
                let (pass, fail) = match kw {
                    "minimum" => (b, b - step),
                    "maximum" => (b, b + step),
                    "exclusiveMinimum" => (b + step, b),
                    _ => (b - step, b),
                };
                (json!(pass), json!(fail))
            };
            let at_pass = issues_at(&job_with(b, pass.clone()), &path);
            if !at_pass.is_empty() {
                wrong.push(format!(
                    "{path} = {pass} ({kw} {bound}) is refused: {at_pass:?}"
                ));
            }
            if issues_at(&job_with(b, fail.clone()), &path).is_empty() {
                wrong.push(format!("{path} = {fail} (past {kw} {bound}) is accepted"));
            }
            checked.push(format!("{path} {kw}"));
        }
    }
    assert!(
        wrong.is_empty(),
        "the schema's bounds and src/spec/constraints.rs disagree:\n{}",
        wrong.join("\n")
    );
    // the walk reached the whole spec: a few bounds from every part of it
    for want in [
        "exposure_s exclusiveMinimum",
        "specimen.size_um[2] exclusiveMinimum",
        "specimen.medium.anisotropy exclusiveMaximum",
        "specimen.medium.scattering_per_um.b maximum",
        "specimen.medium.absorption_per_um[0][1] minimum",
        "specimen.objects[0].soma_radius_um minimum",
        "specimen.objects[0].label maximum",
        "dyes[0].quantum_yield maximum",
        "objective.pixels[1] maximum",
        "camera.noise.maps.gain_spread maximum",
        "camera.qe.tabulated[0][1] maximum",
        "channels[0].filter.bandpass_nm[1] exclusiveMinimum",
        "stack.count maximum",
        "sampling.scattering_photons minimum",
        "acquisition.dyes.EGFP.lifetime_ns maximum",
    ] {
        assert!(
            checked.iter().any(|c| c == want),
            "{want} not checked; checked: {checked:#?}"
        );
    }
}
