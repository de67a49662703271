//! The viewer page: `GET /` and its assets under `/viewer/`, the files of `viewer/` and the
//! bundled `scenes/*.json` embedded at compile time (no CDN, no build step). The page talks
//! to the /v1 API from the same origin; it holds no data itself, so it is served without
//! the token (the page asks for one and sends it with every /v1 request).

use super::error::ApiError;
use axum::extract::Path;
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde_json::json;

const INDEX_HTML: &str = include_str!("../../viewer/index.html");

/// The assets under `/viewer/`: (file name, content type, text).
const ASSETS: &[(&str, &str, &str)] = &[
    (
        "app.js",
        "text/javascript; charset=utf-8",
        include_str!("../../viewer/app.js"),
    ),
    (
        "app.css",
        "text/css; charset=utf-8",
        include_str!("../../viewer/app.css"),
    ),
];

/// The bundled scenes the page offers: (file name, text). A test checks this lists every
/// file in `scenes/`.
pub const SCENES: &[(&str, &str)] = &[
    (
        "gfp-beads.json",
        include_str!("../../scenes/gfp-beads.json"),
    ),
    (
        "two-colour.json",
        include_str!("../../scenes/two-colour.json"),
    ),
    (
        "cortex-block.json",
        include_str!("../../scenes/cortex-block.json"),
    ),
    (
        "bessel-beads.json",
        include_str!("../../scenes/bessel-beads.json"),
    ),
    (
        "scattering-halo.json",
        include_str!("../../scenes/scattering-halo.json"),
    ),
    (
        "pivot-shadows.json",
        include_str!("../../scenes/pivot-shadows.json"),
    ),
    (
        "cleared-window.json",
        include_str!("../../scenes/cleared-window.json"),
    ),
    (
        "cleared-index.json",
        include_str!("../../scenes/cleared-index.json"),
    ),
    (
        "brightness-cube.json",
        include_str!("../../scenes/brightness-cube.json"),
    ),
    (
        "beads-depth.json",
        include_str!("../../scenes/beads-depth.json"),
    ),
];

/// What the page may load: only its own origin; no inline script or style, so even markup
/// that slipped into the page could not run.
const CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; \
    connect-src 'self'; img-src 'self' data:; base-uri 'none'; form-action 'none'; \
    frame-ancestors 'none'";

fn page(ctype: &'static str, body: impl IntoResponse) -> Response {
    (
        [
            (header::CONTENT_TYPE, HeaderValue::from_static(ctype)),
            (
                header::CONTENT_SECURITY_POLICY,
                HeaderValue::from_static(CSP),
            ),
            (
                header::X_CONTENT_TYPE_OPTIONS,
                HeaderValue::from_static("nosniff"),
            ),
            (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
        ],
        body,
    )
        .into_response()
}

/// `GET /`: the viewer page.
pub async fn index() -> Response {
    page("text/html; charset=utf-8", INDEX_HTML)
}

/// `GET /viewer/{asset}`: the page's script and style, and `scenes.json` (the bundled
/// scenes as `{"scenes": [{"file", "text"}]}`).
pub async fn asset(Path(name): Path<String>) -> Result<Response, ApiError> {
    if name == "scenes.json" {
        let scenes: Vec<_> = SCENES
            .iter()
            .map(|(file, text)| json!({ "file": file, "text": text }))
            .collect();
        let body = json!({ "scenes": scenes }).to_string();
        return Ok(page("application/json", body));
    }
    ASSETS
        .iter()
        .find(|(file, _, _)| *file == name)
        .map(|&(_, ctype, text)| page(ctype, text))
        .ok_or_else(|| ApiError::NotFound(format!("no viewer asset {name}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bundled_scene_is_offered_and_parses() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".json"))
            .collect();
        on_disk.sort();
        let mut offered: Vec<String> = SCENES.iter().map(|(f, _)| f.to_string()).collect();
        offered.sort();
        assert_eq!(
            offered, on_disk,
            "viewer::SCENES must list every scenes/*.json"
        );
        for (file, text) in SCENES {
            let v: serde_json::Value = serde_json::from_str(text).unwrap();
            assert!(v["version"].is_number(), "{file}");
        }
    }
}
