//! The layers of ARCHITECTURE.md ("Layers"), kept true: every `crate::…` path in a file of
//! `src/` (in `use` lines, grouped `use crate::{…}` lists and inline paths, test modules
//! included) must name a module of the file's own layer or of one below it. A new top-level
//! module must be given a layer here (and in ARCHITECTURE.md) before it can be used.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Bottom to top. Modules on one line are one layer and may use each other.
const LAYERS: &[&[&str]] = &[
    &["rng"],
    &["physics"],
    &["spec"],
    &["files", "machine"],
    &["specimen"],
    &["scene"],
    &["render"],
    &["output"],
    &["job"],
    &["queue"],
    &["service"],
    &["commands"],
    &["cli", "main"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a file of `src/` belongs to (`src/render/film.rs` → `render`,
/// `src/job.rs` → `job`); `None` for the crate root.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib").then_some(name)
}

fn ident_at(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// The top-level modules named after `crate::` in `code`: `crate::a::b` gives `a`,
/// `crate::{a::x, b}` gives `a` and `b` (nested braces below the first level are paths
/// inside those modules and are skipped).
fn crate_paths(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == '$') {
            continue; // `lsfm_crate::` or a macro's `$crate::`
        }
        if let Some(list) = rest.strip_prefix('{') {
            let mut depth = 1;
            let mut at_item_start = true;
            for (k, c) in list.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => at_item_start = true,
                    c if at_item_start && depth == 1 && !c.is_whitespace() => {
                        found.push(ident_at(&list[k..]));
                        at_item_start = false;
                    }
                    _ => {}
                }
            }
        } else {
            found.push(ident_at(rest));
        }
    }
    found
}

/// Drops `//` comments (doc comments included), so prose that mentions a path is not an
/// import. Good enough for this code base: no string literal in `src/` holds `crate::`.
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_module_imports_only_its_own_layer_or_those_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut violations = Vec::new();
    let mut unplaced = BTreeMap::new();
    for f in &files {
        let Some(module) = module_of(&src, f) else {
            continue;
        };
        let Some(own) = layer_of(&module) else {
            unplaced.insert(module, f.display().to_string());
            continue;
        };
        let code = without_comments(&std::fs::read_to_string(f).unwrap());
        assert!(
            !code.contains("super::super::super"),
            "{}: reaches the crate root through super::, use crate:: instead",
            f.display()
        );
        for used in crate_paths(&code) {
            match layer_of(&used) {
                Some(l) if l <= own => {}
                Some(l) => violations.push(format!(
                    "{} (layer {own}, {module}) uses crate::{used} (layer {l})",
                    f.strip_prefix(&src).unwrap().display()
                )),
                None => unplaced
                    .insert(used, f.display().to_string())
                    .map_or((), |_| ()),
            }
        }
    }
    assert!(
        unplaced.is_empty(),
        "modules without a layer in tests/layering.rs: {unplaced:?}"
    );
    assert!(
        violations.is_empty(),
        "imports that run up the layers:\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_path_scanner_sees_grouped_and_inline_paths() {
    let code = "use crate::{render::{self, Control}, spec::Limits};\nlet x = crate::job::prepare();\nmacro $crate::rng";
    assert_eq!(crate_paths(code), ["render", "spec", "job"]);
    assert_eq!(
        crate_paths(&without_comments("// crate::service\nuse crate::rng;")),
        ["rng"]
    );
    // the check itself fails on an upward import
    assert!(layer_of("service").unwrap() > layer_of("render").unwrap());
}
