//! The built-in dyes against the measured curves they were fitted to, and real filter and
//! camera QE curves loaded through the job spec. The measured data live in
//! `$LSFM_REFERENCE_DIR` (the reference data set, kept outside the repository) and are not
//! the project's to ship: tests that need them say they were skipped when the variable is
//! unset.
//!
//! Which dye is compared to which file, and why (dyes.tsv, column `spectra_fitted_to`):
//! each dye is compared with the very curves its log-normal bands were fitted to. The fit's
//! own largest error e (`ex_fit_max_error`, `em_fit_max_error`: absolute, against the
//! peak-normalised curve over 350–800 nm) bounds the fitted band sum's difference from the
//! curve. The project keeps the shape, not the fitted amplitude: it normalises the band sum
//! to peak 1 (excitation) or unit area (emission, renormalised to peak 1 here). The fit's
//! maximum m is within e of 1, so that rescaling moves a value v ≤ 1 by at most
//! v·|1 − 1/m| ≤ e / (1 − e). Tolerance: e + e / (1 − e) + [`MARGIN`]. Measured: EYFP
//! emission uses most of it (|Δ| 0.0176 with e = 0.0107, at its narrow peak); most dyes
//! stay within e + 0.002.
//!
//! | dye | excitation file | emission file |
//! |---|---|---|
//! | EGFP, mCherry, mNeonGreen, mOrange2 | FPbase `<dye>_ex.csv` | FPbase `<dye>_em.csv` |
//! | ECFP | `spekcheck_CFP_abs.csv` | `spekcheck_CFP_em.csv` |
//! | EYFP | `spekcheck_YFP_abs.csv` | `spekcheck_YFP_em.csv` |
//! | mTurquoise, mScarlet | `spekcheck_<dye>_abs.csv` | `spekcheck_<dye>_em.csv` |
//! | mRFP1 | `spekcheck_mRFP_abs.csv` | `spekcheck_mRFP_em.csv` |
//! | AlexaFluor488/568/647 | `spekcheck_Alexa-<n>_abs.csv` | `spekcheck_Alexa-<n>_em.csv` |
//! | DAPI | `spekcheck_DAPI_abs.csv` | `spekcheck_DAPI_em.csv` |
//! | DsRed | `ultraliser_rfp_ex.csv` (the "rfp" of the Abdellah et al. 2015 group, see docs/physics.md; 555/583 nm) | `ultraliser_rfp_em.csv` |
//! | tdTomato | `ultraliser_tdTomato_ex.csv` | `ultraliser_tdTomato_em.csv` |
//!
//! SpekCheck's curves are absorption spectra, which for one-photon excitation have the
//! excitation spectrum's shape ($LSFM_REFERENCE_DIR/PROVENANCE.md); the fits were made to
//! these same files, so no extra allowance is needed for that.

use crate::common;

use common::{read_csv, reference_dir};
use lsfm::files::DataDir;
use lsfm::job;
use lsfm::physics::dye::{builtin, find_builtin, Dye};
use lsfm::physics::spectrum::Spectrum;
use lsfm::spec::Limits;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// Allowance beyond the fit's own error. The built-in spectrum is the band sum sampled at
/// 1 nm and linearly interpolated in between: for the narrowest band here (FWHM ≈ 20 nm,
/// curvature ≤ 8 ln2 / FWHM² ≈ 0.014 nm⁻² of the peak) that is at most h²/8 · f'' ≈ 0.002;
/// the emission is renormalised from unit area to peak 1 over 1 nm bins (≤ 0.001 more).
/// 0.005 covers both with room. The resulting tolerances (0.009–0.04) are far below what a
/// wrong dye gives: EGFP against mNeonGreen's emission curve differs by 0.51, DsRed against
/// mCherry's excitation by 0.94 (see `comparison_tells_a_wrong_dye_from_the_right_one`).
const MARGIN: f64 = 0.005;

/// Peaks within 3 nm of the measured curve's maximum (the brief's bound; the 1 nm grid and
/// flat-topped curves account for 1–2 nm).
const PEAK_NM: f64 = 3.0;

/// The reference files of each built-in dye (see the table in the module docs).
fn files_of(dye: &str) -> (String, String) {
    let fpbase = |d: &str| (format!("{d}_ex.csv"), format!("{d}_em.csv"));
    let spek = |d: &str| {
        (
            format!("spekcheck_{d}_abs.csv"),
            format!("spekcheck_{d}_em.csv"),
        )
    };
    let ultra = |d: &str| {
        (
            format!("ultraliser_{d}_ex.csv"),
            format!("ultraliser_{d}_em.csv"),
        )
    };
    match dye {
        "EGFP" | "mCherry" | "mNeonGreen" | "mOrange2" => fpbase(dye),
        "ECFP" => spek("CFP"),
        "EYFP" => spek("YFP"),
        "mTurquoise" | "mScarlet" => spek(dye),
        "mRFP1" => spek("mRFP"),
        "AlexaFluor488" => spek("Alexa-488"),
        "AlexaFluor568" => spek("Alexa-568"),
        "AlexaFluor647" => spek("Alexa-647"),
        "DAPI" => spek("DAPI"),
        "DsRed" => ultra("rfp"),
        "tdTomato" => ultra("tdTomato"),
        other => panic!("no reference curves mapped for {other}"),
    }
}

/// The project's dye table (data/dyes.tsv), as rows of column name → value.
fn dye_table() -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/dyes.tsv"))
        .expect("data/dyes.tsv");
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
    lines
        .map(|l| {
            header
                .iter()
                .zip(l.split('\t'))
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn num(row: &BTreeMap<String, String>, col: &str) -> f64 {
    row[col]
        .parse()
        .unwrap_or_else(|e| panic!("{col} = {:?}: {e}", row[col]))
}

/// Largest |built-in − measured| over the measured points within 350–800 nm, both peak 1,
/// and the wavelength where it occurs.
fn max_abs_diff(builtin_peak1: &Spectrum, measured: &[[f64; 2]]) -> (f64, f64) {
    measured
        .iter()
        .filter(|p| (350.0..=800.0).contains(&p[0]))
        .map(|p| ((builtin_peak1.at(p[0]) - p[1]).abs(), p[0]))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
}

/// Wavelength of the measured curve's maximum within 350–800 nm.
fn measured_peak(measured: &[[f64; 2]]) -> f64 {
    measured
        .iter()
        .filter(|p| (350.0..=800.0).contains(&p[0]))
        .fold([0.0, f64::MIN], |a, p| if p[1] > a[1] { *p } else { a })[0]
}

fn emission_peak1(d: &Dye) -> Spectrum {
    d.emission.scaled(1.0 / d.emission.max())
}

#[test]
fn builtin_dyes_are_the_15_of_the_table_with_its_scalars_and_peaks() {
    let table = dye_table();
    assert_eq!(table.len(), 15);
    assert_eq!(builtin().len(), 15);
    for row in &table {
        let name = &row["name"];
        let d = find_builtin(name).unwrap_or_else(|| panic!("{name} is not built in"));
        assert_eq!(&d.name, name);
        assert_eq!(
            d.epsilon,
            num(row, "extinction_coefficient_M-1cm-1"),
            "{name} ε"
        );
        assert_eq!(d.phi, num(row, "quantum_yield"), "{name} φ");
        for alias in row["aliases"].split(',').filter(|a| !a.is_empty()) {
            assert_eq!(
                find_builtin(&alias.to_lowercase()).map(|d| &d.name),
                Some(name),
                "alias {alias}"
            );
        }
        // the table's peaks are those of the fitted band sums, on the 1 nm grid
        assert!(
            (d.excitation.peak_nm() - num(row, "ex_peak_nm")).abs() <= 1.0,
            "{name}: excitation peak {} vs table {}",
            d.excitation.peak_nm(),
            row["ex_peak_nm"]
        );
        assert!(
            (d.emission.peak_nm() - num(row, "em_peak_nm")).abs() <= 1.0,
            "{name}: emission peak {} vs table {}",
            d.emission.peak_nm(),
            row["em_peak_nm"]
        );
        // the normalisations of docs/physics.md, eqs. (5) and (6)
        assert!((d.excitation.max() - 1.0).abs() < 1e-12, "{name}");
        assert!((d.emission.integral() - 1.0).abs() < 1e-9, "{name}");
    }
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs the reference data set: build with LSFM_REFERENCE_DIR set (.ci/run does)"
)]
fn builtin_spectra_match_the_measured_curves_they_were_fitted_to() {
    let root = reference_dir();
    let spectra = root.join("spectra");
    let mut failures = Vec::new();
    for row in dye_table() {
        let name = row["name"].as_str();
        let d = find_builtin(name).unwrap();
        let (ex_file, em_file) = files_of(name);
        for (which, file, ours, fit_err) in [
            (
                "excitation",
                &ex_file,
                d.excitation.clone(),
                num(&row, "ex_fit_max_error"),
            ),
            (
                "emission",
                &em_file,
                emission_peak1(d),
                num(&row, "em_fit_max_error"),
            ),
        ] {
            let measured = read_csv(&spectra.join(file));
            assert!(measured.len() > 40, "{file}: {} points", measured.len());
            let (diff, at) = max_abs_diff(&ours, &measured);
            let tol = fit_err + fit_err / (1.0 - fit_err) + MARGIN;
            let peak_m = measured_peak(&measured);
            let peak_b = ours.peak_nm();
            println!(
                "{name:<14} {which:<10} {file:<32} max |Δ| {diff:.4} at {at} nm (fit error {fit_err}, tolerance {tol:.4}); peak {peak_b} vs {peak_m} nm"
            );
            if diff > tol {
                failures.push(format!(
                    "{name} {which} vs {file}: max |Δ| {diff:.4} at {at} nm > {tol:.4}"
                ));
            }
            if (peak_b - peak_m).abs() > PEAK_NM {
                failures.push(format!(
                    "{name} {which} vs {file}: peak {peak_b} nm, measured {peak_m} nm"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs the reference data set: build with LSFM_REFERENCE_DIR set (.ci/run does)"
)]
fn comparison_tells_a_wrong_dye_from_the_right_one() {
    // the tolerance is meaningful only if a wrong spectrum fails it by far
    let root = reference_dir();
    let measured = read_csv(&root.join("spectra/mNeonGreen_em.csv"));
    let egfp = emission_peak1(find_builtin("EGFP").unwrap());
    let (diff, _) = max_abs_diff(&egfp, &measured);
    println!("EGFP vs mNeonGreen emission: max |Δ| {diff:.3}");
    assert!(
        diff > 0.1,
        "EGFP vs mNeonGreen emission differ by only {diff}"
    );
    let measured = read_csv(&root.join("spectra/mCherry_ex.csv"));
    let (diff, _) = max_abs_diff(&find_builtin("DsRed").unwrap().excitation, &measured);
    println!("DsRed vs mCherry excitation: max |Δ| {diff:.3}");
    assert!(
        diff > 0.1,
        "DsRed vs mCherry excitation differ by only {diff}"
    );
}

/// A valid job whose one channel uses `filter` and whose camera uses `qe`, with its data
/// directory at `root`; returns the channel's F(λ) and the camera's Q(λ).
fn load_curves(root: &Path, filter: Value, qe: Value) -> (Spectrum, Spectrum) {
    let mut j = common::minimal_job();
    j["channels"][0]["filter"] = filter;
    j["camera"] = json!({ "qe": qe });
    let p = job::prepare(&j.to_string(), &Limits::default(), &DataDir::confined(root))
        .unwrap_or_else(|e| panic!("{e}"));
    (p.scene.channels[0].transmission.clone(), p.scene.qe.clone())
}

fn assert_in_unit_range(s: &Spectrum, what: &str) {
    for (i, v) in s.values().iter().enumerate() {
        assert!((0.0..=1.0).contains(v), "{what}: {v} at {} nm", 350 + i);
    }
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs the reference data set: build with LSFM_REFERENCE_DIR set (.ci/run does)"
)]
fn measured_filters_load_through_the_job_spec_with_their_passbands() {
    let root = reference_dir();
    let dir = root.join("filters");
    // (file, wavelengths that must pass > 0.8, wavelengths that must be blocked < 0.05)
    let cases: [(&str, &[f64], &[f64]); 9] = [
        (
            "EM-525-50.csv",
            &[510.0, 525.0, 540.0],
            &[450.0, 488.0, 600.0],
        ),
        ("EM-525-45.csv", &[525.0], &[488.0, 600.0]),
        ("ET-525-36m.csv", &[525.0], &[488.0, 600.0]),
        ("EM-447-60.csv", &[447.0], &[380.0, 525.0]),
        ("EM-600-50m.csv", &[600.0], &[525.0, 561.0, 700.0]),
        ("EM-609-54.csv", &[609.0], &[525.0, 561.0]),
        ("EM-575-lp.csv", &[600.0, 650.0, 700.0], &[488.0, 525.0]),
        ("ET-700-75m.csv", &[700.0], &[561.0, 640.0]),
        ("FF01-676-37.csv", &[676.0], &[561.0, 640.0]),
    ];
    for (file, pass, block) in cases {
        let (f, _) = load_curves(&dir, json!({ "csv": file }), json!("ideal"));
        assert_in_unit_range(&f, file);
        for l in pass {
            assert!(f.at(*l) > 0.8, "{file}: T({l} nm) = {}", f.at(*l));
        }
        for l in block {
            assert!(f.at(*l) < 0.05, "{file}: T({l} nm) = {}", f.at(*l));
        }
    }
    // every file loads, stays in 0..1 and equals its own points linearly interpolated
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let file = path.file_name().unwrap().to_str().unwrap().to_string();
        let (f, _) = load_curves(&dir, json!({ "csv": file }), json!("ideal"));
        assert_in_unit_range(&f, &file);
        let pts = read_csv(&path);
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            for l in (a[0].ceil() as i64)..=(b[0].floor() as i64) {
                let l = l as f64;
                if !(350.0..=800.0).contains(&l) || b[0] <= a[0] {
                    continue;
                }
                let want = (a[1] + (b[1] - a[1]) * (l - a[0]) / (b[0] - a[0])).min(1.0);
                assert!(
                    (f.at(l) - want).abs() < 1e-9,
                    "{file}: T({l}) = {} but the file says {want}",
                    f.at(l)
                );
            }
        }
        n += 1;
    }
    assert_eq!(n, 18, "filter files");
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs the reference data set: build with LSFM_REFERENCE_DIR set (.ci/run does)"
)]
fn measured_camera_qe_loads_through_the_job_spec() {
    let root = reference_dir();
    let dir = root.join("detectors");
    // (file, peak QE from the maker's curve: at least this within 450–650 nm)
    let cases = [
        ("Prime95B_QE.csv", 0.9),
        ("PrimeBSI_QE.csv", 0.9),
        ("Andor-iXon-ultra_QE.csv", 0.85),
        ("Hamamatsu-Flash4.0v2_QE.csv", 0.75),
        ("Andor-Neo_QE.csv", 0.5),
        ("Sony_ICX285_CCD_QE.csv", 0.6),
    ];
    for (file, peak) in cases {
        let (_, q) = load_curves(&dir, json!("none"), json!({ "csv": file }));
        assert_in_unit_range(&q, file);
        let best = (450..=650).map(|l| q.at(l as f64)).fold(0.0, f64::max);
        assert!(best >= peak, "{file}: best QE {best} < {peak}");
        assert!(best < 1.0, "{file}: QE reaches 1");
        // silicon: QE falls toward the near infrared
        assert!(q.at(800.0) < best, "{file}");
    }
    // a QE curve that exists only from 400 nm is zero below it (docs/jobspec.md §1: zero outside)
    let (_, q) = load_curves(
        &dir,
        json!("none"),
        json!({ "csv": "Sony_ICX285_CCD_QE.csv" }),
    );
    assert_eq!(q.at(390.0), 0.0);
    assert!(q.at(400.0) > 0.5);
}

#[test]
fn cli_dyes_json_lists_the_15_dyes_with_peaks_and_brightness() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .args(["dyes", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let dyes = v["dyes"].as_array().expect("dyes array");
    assert_eq!(dyes.len(), 15);
    for row in dye_table() {
        let name = &row["name"];
        let d = dyes
            .iter()
            .find(|d| d["name"] == name.as_str())
            .unwrap_or_else(|| panic!("{name} not listed"));
        let f = |k: &str| d[k].as_f64().unwrap_or_else(|| panic!("{name}: no {k}"));
        let b = find_builtin(name).unwrap();
        assert_eq!(f("excitation_peak_nm"), b.excitation.peak_nm());
        assert_eq!(f("emission_peak_nm"), b.emission.peak_nm());
        assert_eq!(
            f("extinction_coefficient"),
            num(&row, "extinction_coefficient_M-1cm-1")
        );
        assert_eq!(f("quantum_yield"), num(&row, "quantum_yield"));
        let brightness =
            num(&row, "extinction_coefficient_M-1cm-1") * num(&row, "quantum_yield") / 1000.0;
        assert!((f("brightness") - brightness).abs() < 1e-9, "{name}");
    }
    // the table form names every dye too
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .arg("dyes")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    for d in builtin() {
        assert!(
            text.contains(&d.name),
            "{} missing from `lsfm dyes`",
            d.name
        );
    }
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs the reference data set: build with LSFM_REFERENCE_DIR set (.ci/run does)"
)]
fn a_dye_from_a_measured_csv_keeps_its_peaks() {
    // users add dyes from two-column CSVs such as FPbase exports (docs/jobspec.md §7)
    let root = reference_dir();
    let mut j = common::minimal_job();
    j["dyes"] = json!([{ "name": "measured-egfp", "extinction_coefficient": 55900,
                         "quantum_yield": 0.6,
                         "excitation": { "csv": "EGFP_ex.csv" },
                         "emission": { "csv": "EGFP_em.csv" } }]);
    j["specimen"]["objects"][0]["dye"] = json!("measured-egfp");
    let p = job::prepare(
        &j.to_string(),
        &Limits::default(),
        &DataDir::confined(root.join("spectra")),
    )
    .expect("measured CSV dye loads");
    let d = &p.scene.dyes[0];
    let measured_ex = read_csv(&root.join("spectra/EGFP_ex.csv"));
    let measured_em = read_csv(&root.join("spectra/EGFP_em.csv"));
    assert!((d.excitation.peak_nm() - measured_peak(&measured_ex)).abs() <= 1.0);
    assert!((d.emission.peak_nm() - measured_peak(&measured_em)).abs() <= 1.0);
    assert!((d.emission.integral() - 1.0).abs() < 1e-9);
    // and it is close to the built-in EGFP (within the fit errors)
    let b = find_builtin("EGFP").unwrap();
    let (dx, _) = max_abs_diff(&b.excitation, &measured_ex);
    assert!(dx < 0.0054 + MARGIN);
}
