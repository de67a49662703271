//! Tests that need the reference data set (measured spectra, filters, cameras, neurons: not
//! the project's to ship) are compiled as ignored, with the reason in `cargo test`'s own
//! summary, unless `LSFM_REFERENCE_DIR` names it at build time; then they run, and fail
//! like any other test. Tests that need Python readers (`LSFM_PYTHON`) work the same way,
//! and so do the shared queue's, which start throwaway PostgreSQL clusters with the server
//! binaries (`initdb`, `pg_ctl`) in the directory `LSFM_PG_BIN` names.
//! The viewer page's browser test needs `LSFM_CHROMIUM` (the operating system's Chromium,
//! which Playwright in `LSFM_PYTHON`'s venv drives) as well.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=LSFM_REFERENCE_DIR");
    println!("cargo::rustc-check-cfg=cfg(lsfm_reference_data)");
    if std::env::var_os("LSFM_REFERENCE_DIR").is_some_and(|d| !d.is_empty()) {
        println!("cargo::rustc-cfg=lsfm_reference_data");
    }
    // the same for the tests that read outputs with independent Python readers (zarr-python
    // in a venv .ci/run makes): LSFM_PYTHON names that venv's interpreter
    println!("cargo::rerun-if-env-changed=LSFM_PYTHON");
    println!("cargo::rustc-check-cfg=cfg(lsfm_python)");
    if std::env::var_os("LSFM_PYTHON").is_some_and(|d| !d.is_empty()) {
        println!("cargo::rustc-cfg=lsfm_python");
    }
    println!("cargo::rerun-if-env-changed=LSFM_PG_BIN");
    println!("cargo::rustc-check-cfg=cfg(lsfm_postgres)");
    if std::env::var_os("LSFM_PG_BIN").is_some_and(|d| !d.is_empty()) {
        println!("cargo::rustc-cfg=lsfm_postgres");
    }
    // the viewer page's browser test: the operating system's Chromium, driven by Playwright
    // from LSFM_PYTHON's venv
    println!("cargo::rerun-if-env-changed=LSFM_CHROMIUM");
    println!("cargo::rustc-check-cfg=cfg(lsfm_chromium)");
    if std::env::var_os("LSFM_CHROMIUM").is_some_and(|d| !d.is_empty()) {
        println!("cargo::rustc-cfg=lsfm_chromium");
    }
}
