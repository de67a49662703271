//! api/openapi.yaml and the router's route table must list the same routes, and the
//! committed document must be what `lsfm openapi` generates (its job-spec schemas from the
//! Rust types).

use lsfm::service::routes::ROUTES;
use std::collections::BTreeSet;

/// (METHOD, path) pairs under `paths:` of the committed OpenAPI file: paths are the keys
/// indented by two spaces, operations the `get`/`post`/... keys indented by four under them.
fn openapi_routes(text: &str) -> BTreeSet<(String, String)> {
    const METHODS: [&str; 8] = [
        "get", "put", "post", "delete", "options", "head", "patch", "trace",
    ];
    let mut out = BTreeSet::new();
    let mut in_paths = false;
    let mut path: Option<String> = None;
    for line in text.lines() {
        if !line.starts_with(' ') && !line.trim().is_empty() {
            in_paths = line.trim_end() == "paths:";
            path = None;
            continue;
        }
        if !in_paths {
            continue;
        }
        if let Some(rest) = line.strip_prefix("  ") {
            if !rest.starts_with(' ') {
                path = rest
                    .trim_end()
                    .strip_suffix(':')
                    .map(|p| p.trim_matches('\'').to_string());
                continue;
            }
            if let (Some(p), Some(key)) = (&path, rest.strip_prefix("  ")) {
                if !key.starts_with(' ') {
                    let k = key.trim_end().trim_end_matches(':');
                    if METHODS.contains(&k) {
                        out.insert((k.to_uppercase(), p.clone()));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn openapi_file_and_router_list_the_same_routes() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/api/openapi.yaml")).unwrap();
    assert!(text.starts_with("openapi: 3.1"), "OpenAPI 3.1");
    let documented = openapi_routes(&text);
    let served: BTreeSet<(String, String)> = ROUTES
        .iter()
        .map(|(m, p)| (m.to_string(), p.to_string()))
        .collect();
    let missing: Vec<_> = served.difference(&documented).collect();
    let extra: Vec<_> = documented.difference(&served).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "served but not in api/openapi.yaml: {missing:?}; documented but not served: {extra:?}"
    );
}

#[test]
fn the_route_parser_sees_a_drifted_file() {
    let text = "openapi: 3.1.0\npaths:\n  /a:\n    parameters: []\n    get:\n      x: 1\n  /b/{id}:\n    delete:\n      y: 2\ncomponents:\n  /c:\n    get: {}\n";
    let got = openapi_routes(text);
    let want: BTreeSet<(String, String)> = [("GET", "/a"), ("DELETE", "/b/{id}")]
        .iter()
        .map(|(m, p)| (m.to_string(), p.to_string()))
        .collect();
    assert_eq!(got, want);
}

#[test]
fn the_committed_document_is_what_the_code_generates() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/api/openapi.yaml");
    let text = std::fs::read_to_string(path).unwrap();
    let generated = lsfm::service::openapi::document(&text).expect("the markers are there");
    if generated != text {
        let line = text
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .map_or(text.lines().count().min(generated.lines().count()), |i| i)
            + 1;
        panic!(
            "api/openapi.yaml is not what the spec types generate (first difference at line \
             {line}); regenerate it with `cargo build && target/debug/lsfm openapi > api/openapi.yaml`"
        );
    }
    // the generated block holds the job spec, referred to by the request body
    assert!(text.contains("\n    JobSpec:\n"), "JobSpec is generated");
    assert!(text.contains("$ref: '#/components/schemas/JobSpec'"));
}
