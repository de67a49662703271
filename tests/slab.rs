//! `lsfm slab` and `lsfm bench-transport` (docs/physics.md §14): the photon-transport
//! kernel against the reference table of slab reflectance and transmittance
//! (`$LSFM_REFERENCE_DIR/transport/slab-rt.csv`: adding-doubling values, Prahl's method;
//! its first row is the case MCML's paper checks), determinism over threads, and the
//! commands' exits on bad input.
//!
//! The reference criterion is the issue's: for 10⁶ photons, every row's total reflectance
//! and total transmittance within 3 standard errors and within 0.002 of the table. A
//! fraction's standard error is that of a mean of 10⁶ indicator values, √(p(1 − p)/(N − 1))
//! (docs/physics.md, eq. (61)): 1.4–5.0 × 10⁻⁴ on these rows, so 3 SE is the binding
//! bound (0.0004–0.0015) and 0.002 is never the one that decides. The table's own error
//! (about 10⁻⁴ for 16 quadrature points) is a fraction of one SE.

use crate::common;

use common::{assert_no_panic, reference_dir, run_lsfm};
use lsfm::commands::photon_chunks::CHUNK;
use lsfm::commands::slab;
use lsfm::physics::transport::slab::{Slab, SlabParams};
use serde_json::Value;
use std::path::Path;
use std::process::Output;

/// Photons per reference row (the 10⁶).
const PHOTONS: u64 = 1_000_000;
/// Seed of the reference rows: the command's default, so `lsfm slab` prints these numbers.
const SEED: u64 = 0;

fn lsfm(args: &[&str]) -> Output {
    run_lsfm(args, Path::new("."))
}

/// The reference table's rows, by its header's column names.
fn reference_rows() -> Vec<(SlabParams, f64, f64)> {
    let path = reference_dir().join("transport").join("slab-rt.csv");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{}: no column {name}", path.display()))
    };
    let c = [
        "albedo",
        "optical_thickness",
        "g",
        "n_slab",
        "R_total",
        "T_total",
    ]
    .map(col);
    lines
        .map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .map(|v| {
                    v.trim()
                        .parse()
                        .unwrap_or_else(|_| panic!("{}: bad number in {l:?}", path.display()))
                })
                .collect();
            let p = SlabParams::in_air(f[c[0]], f[c[1]], f[c[2]], f[c[3]]);
            (p, f[c[4]], f[c[5]])
        })
        .collect()
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs the reference data set: build with LSFM_REFERENCE_DIR set (.ci/run does)"
)]
fn slab_reflectance_and_transmittance_match_adding_doubling_within_3_se_and_0_002() {
    let rows = reference_rows();
    assert!(rows.len() >= 10, "the table has {} rows", rows.len());
    let t0 = std::time::Instant::now();
    let mut failures = Vec::new();
    for (p, r_ref, t_ref) in rows {
        let r = slab::run(p, PHOTONS, SEED).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        let f = r.fractions;
        for (what, got, want) in [
            ("R_total", f.reflectance, r_ref),
            ("T_total", f.transmittance, t_ref),
        ] {
            let d = got.value - want;
            let z = d / got.standard_error;
            println!(
                "a {} b {} g {} n {}: {what} {:.5} ± {:.5} vs {want:.5} ({z:+.2} SE)",
                p.albedo, p.optical_thickness, p.g, p.n, got.value, got.standard_error
            );
            if d.abs() > 3.0 * got.standard_error || d.abs() > 0.002 {
                failures.push(format!(
                    "a {} b {} g {} n {}: {what} {:.5} ± {:.5}, table {want:.5} ({z:+.2} SE)",
                    p.albedo, p.optical_thickness, p.g, p.n, got.value, got.standard_error
                ));
            }
        }
    }
    println!(
        "{PHOTONS} photons per row in {:.2} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn slab_counts_are_the_same_bytes_on_one_thread_and_on_two() {
    // index mismatch on both faces, scattering, absorption; a photon count that leaves the
    // last chunk part-full
    let p = SlabParams {
        albedo: 0.9,
        optical_thickness: 3.0,
        g: 0.8,
        n: 1.4,
        n_above: 1.0,
        n_below: 1.33,
    };
    let photons = 20 * CHUNK + 123;
    let slab = Slab::new(p).unwrap();
    let on = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| slab::run(p, photons, 9).unwrap())
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.counts, two.counts);
    assert_eq!(
        serde_json::to_vec(&one.json()).unwrap(),
        serde_json::to_vec(&two.json()).unwrap()
    );
    // every photon ends one way: R + T + A = 1 in counts
    let c = one.counts;
    assert_eq!(c.photons, photons);
    assert_eq!(
        c.specular + c.reflected + c.transmitted + c.absorbed,
        photons
    );
    // and the streams are the photons', not the threads': another seed differs
    assert_ne!(slab::simulate(&slab, photons, 10), c);
}

#[test]
fn cli_slab_prints_fractions_that_add_up_to_one() {
    let o = lsfm(&[
        "slab",
        "--albedo",
        "0.9",
        "--optical-thickness",
        "1",
        "--g",
        "-0.3",
        "--n",
        "1.33",
        "--n-below",
        "1.5",
        "--photons",
        "2e4",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(v["photons"], 20_000);
    assert_eq!(v["slab"]["g"], -0.3);
    assert_eq!(v["slab"]["n_below"], 1.5);
    let x = |k: &str| v[k]["value"].as_f64().unwrap();
    let (r, t, a) = (x("reflectance"), x("transmittance"), x("absorbed"));
    assert!((r + t + a - 1.0).abs() < 1e-12, "{r} {t} {a}");
    assert!(x("specular_reflectance") <= r && x("unscattered_transmittance") <= t);
    for k in ["reflectance", "transmittance", "absorbed"] {
        let se = v[k]["standard_error"].as_f64().unwrap();
        assert!(se > 0.0 && se < 0.01, "{k}: {se}");
    }
    // the text form says the same
    let o = lsfm(&[
        "slab",
        "--albedo",
        "0.9",
        "--optical-thickness",
        "1",
        "--g",
        "0.5",
        "--n",
        "1",
        "--photons",
        "1000",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0));
    for w in [
        "total reflectance",
        "total transmittance",
        "absorbed",
        " ± ",
    ] {
        assert!(out.contains(w), "{out}");
    }
}

#[test]
fn cli_slab_refuses_bad_input_with_exit_2_naming_the_flag_the_range_and_the_value() {
    let good = [
        ("--albedo", "0.9"),
        ("--optical-thickness", "2"),
        ("--g", "0.75"),
        ("--n", "1.4"),
    ];
    for (flag, value, says) in [
        ("--albedo", "1.5", "--albedo: must be within 0–1, got 1.5"),
        ("--albedo", "-0.1", "--albedo: must be within 0–1, got -0.1"),
        (
            "--optical-thickness",
            "-1",
            "--optical-thickness: must be ≥ 0 and finite, got -1",
        ),
        (
            "--optical-thickness",
            "inf",
            "--optical-thickness: must be ≥ 0 and finite, got inf",
        ),
        ("--g", "1", "--g: must be > −1 and < 1, got 1"),
        ("--g", "-1", "--g: must be > −1 and < 1, got -1"),
        ("--g", "NaN", "--g: must be > −1 and < 1, got NaN"),
        ("--n", "0.9", "--n: must be ≥ 1 and finite, got 0.9"),
        ("--n-above", "0", "--n-above: must be ≥ 1 and finite, got 0"),
        (
            "--n-below",
            "0.5",
            "--n-below: must be ≥ 1 and finite, got 0.5",
        ),
        ("--photons", "0", "--photons: must be within 2–"),
        ("--photons", "1e12", "--photons: must be within 2–"),
    ] {
        let mut args = vec!["slab"];
        for (f, v) in good {
            if f != flag {
                args.extend([f, v]);
            }
        }
        args.extend([flag, value]);
        let o = lsfm(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {stderr}");
        assert!(stderr.contains(says), "{flag} {value}: {stderr}");
        assert_no_panic(&stderr);
        assert!(o.stdout.is_empty());
    }
    // intractable: a conservative slab of 10⁹ mean free paths, refused with the estimate
    let o = lsfm(&[
        "slab",
        "--albedo",
        "1",
        "--optical-thickness",
        "1e9",
        "--g",
        "0",
        "--n",
        "1",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--photons: 1000000 photons would take about"),
        "{stderr}"
    );
    // not a number, or not a whole photon count: clap's own usage error, also exit 2
    for (flag, value) in [("--albedo", "high"), ("--photons", "1.5")] {
        let mut args = vec!["slab", "--optical-thickness", "1", "--g", "0", "--n", "1"];
        if flag != "--albedo" {
            args.extend(["--albedo", "0.5"]);
        }
        args.extend([flag, value]);
        let o = lsfm(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(flag) && stderr.contains(value), "{stderr}");
        assert_no_panic(&stderr);
    }
}

#[test]
fn bench_transport_reports_throughput_fractions_and_the_machine() {
    let o = lsfm(&["bench-transport", "--photons", "20000", "--json"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(v["benchmark"], "cube60");
    assert_eq!(v["photons"], 20_000);
    assert!(v["threads"].as_u64().unwrap() >= 1);
    assert!(v["photons_per_ms_per_core"].as_f64().unwrap() > 0.0);
    assert!(!v["machine"]["description"].as_str().unwrap().is_empty());
    let x = |k: &str| v[k]["value"].as_f64().unwrap();
    let (a, e, g) = (x("absorbed"), x("escaped"), x("gated"));
    assert!((a + e + g - 1.0).abs() < 1e-12);
    // 5 ns at n 1.37
    let gate = v["medium"]["time_gate_path_mm"].as_f64().unwrap();
    assert!((gate - 1094.1).abs() < 0.1, "{gate}");
    // the pencil beam starts on a face of a cube 60 mean free paths wide: most photons
    // scatter many times, some 10 % or more are absorbed, most leave
    assert!(v["scatterings_per_photon"].as_f64().unwrap() > 10.0);
    assert!(a > 0.1 && e > 0.5, "absorbed {a}, escaped {e}");
    let o = lsfm(&["bench-transport", "--photons", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--photons: must be within 2–"));
}

/// Check C11 of `lsfm validate` passes: van de Hulst's slab and the absorbing slab's
/// closed forms, within 4 standard errors.
#[test]
fn check_c11_passes() {
    let rows = lsfm::commands::checks_transport::check_transport(
        lsfm::commands::checks::Effort::new(true),
    );
    assert_eq!(rows.len(), 4);
    for r in rows {
        println!(
            "{} expected {} measured {} tolerance {:.2e}",
            r.check, r.expected, r.measured, r.tolerance
        );
        assert!(r.pass, "{r:?}");
    }
}
