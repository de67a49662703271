//! The diffraction PSF (docs/physics.md §16) against what it must reduce to: the Airy
//! pattern and the on-axis sinc² in the paraxial limit, an independent evaluation of the
//! Richards–Wolf integrals at high NA (its own quadrature and its own Bessel functions,
//! not the renderer's), the collection efficiency for the energy, and the geometric
//! model's totals for a rendered image.

use crate::common::{
    assert_no_panic, exr_channel, minimal_job, run_lsfm, scratch, set, sole_issue,
};
use lsfm::commands::checks::{self, Effort};
use lsfm::commands::checks_diffraction;
use lsfm::physics::psf::{density_direct, PsfModel, PsfTable};
use serde_json::json;
use std::f64::consts::PI;

/// J_m(x) from Bessel's integral (1/π) ∫₀^π cos(mτ − x sin τ) dτ by the composite
/// Simpson rule: independent of the libm functions the renderer uses.
pub(crate) fn bessel_integral(m: i32, x: f64) -> f64 {
    let n = 2 * (64 + (x.abs() * 4.0) as usize);
    let h = PI / n as f64;
    let f = |t: f64| (m as f64 * t - x * t.sin()).cos();
    let mut s = f(0.0) + f(PI);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0 / PI
}

/// The vectorial intensity of eq. (75), normalised by eq. (76), with the composite Simpson
/// rule over θ and [`bessel_integral`].
fn richards_wolf(sin_alpha: f64, a: f64, b: f64) -> f64 {
    let alpha = sin_alpha.asin();
    let n = 400;
    let h = alpha / n as f64;
    let mut re = [0.0; 3];
    let mut im = [0.0; 3];
    for i in 0..=n {
        let t = i as f64 * h;
        let w = h / 3.0
            * if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
        let (s, c) = t.sin_cos();
        let base = c.sqrt() * s * w;
        let g = [1.0 + c, s, 1.0 - c];
        for m in 0..3 {
            let v = base * g[m] * bessel_integral(m as i32, a * s);
            re[m] += v * (b * c).cos();
            im[m] += v * (b * c).sin();
        }
    }
    let i2 = |m: usize| re[m] * re[m] + im[m] * im[m];
    (i2(0) + 2.0 * i2(1) + i2(2)) / (16.0 * PI)
}

/// Airy's [2 J₁(v)/v]² (paraxial, in focus).
fn airy(v: f64) -> f64 {
    if v < 1e-9 {
        1.0
    } else {
        let j = 2.0 * bessel_integral(1, v) / v;
        j * j
    }
}

/// In focus at NA/n = 0.1 the table's scalar PSF is Airy's to within the O(sin² α) of the
/// non-paraxial pupil: within 0.5 % of the peak from v = 0 to 12 (its FWHM, the energy
/// inside the first zero and the on-axis sinc² are rows of check C10, asserted below).
#[test]
fn scalar_in_focus_is_the_airy_pattern() {
    let s = 0.1;
    let t = PsfTable::build(PsfModel::Scalar, s, 1.0);
    let peak = t.density(0.0, 0.0);
    for i in 0..60 {
        let v = i as f64 * 0.2;
        let got = t.density(v / s, 0.0) / peak;
        assert!(
            (got - airy(v)).abs() < 5e-3,
            "v = {v}: {got} vs {}",
            airy(v)
        );
    }
}

/// At NA 1.0 and 1.1 in water the table and the direct quadrature match the independent
/// Richards–Wolf evaluation to 0.3 % of the peak, in focus and defocused.
#[test]
fn vectorial_matches_an_independent_richards_wolf_evaluation() {
    for na in [1.0, 1.1] {
        let s: f64 = na / 1.33;
        let t = PsfTable::build(PsfModel::Vectorial, s, 12.0);
        let peak = richards_wolf(s, 0.0, 0.0);
        for &(v, b) in &checks_diffraction::VECTORIAL_POINTS {
            let a = v / s;
            let want = richards_wolf(s, a, b);
            let direct = density_direct(PsfModel::Vectorial, s, a, b);
            let table = t.density(a, b);
            assert!(
                (direct - want).abs() < 1e-4 * peak,
                "NA {na} (v {v}, b {b}): direct {direct} vs {want}"
            );
            assert!(
                (table - want).abs() < 3e-3 * peak,
                "NA {na} (v {v}, b {b}): table {table} vs {want}"
            );
        }
    }
}

/// Every plane of a table holds the collection efficiency (1 − cos α)/2 of eq. (76) up to
/// the tail past its last radius (below 1 %), and far from focus the vectorial pattern
/// approaches the geometric defocus disc: at b tan α = 200 (the disc's radius in a), 95 %
/// of the plane's energy lies within 10 % of the disc's radius.
#[test]
fn energy_and_the_geometric_limit() {
    let s = 0.6f64;
    let tan = s / (1.0 - s * s).sqrt();
    let b = 200.0 / tan;
    let t = PsfTable::build(PsfModel::Vectorial, s, b + 1.0);
    assert!(t.truncated < 0.01, "truncated {}", t.truncated);
    let all = t.encircled_energy(200.0 + 120.0 / s, b);
    let inside = t.encircled_energy(1.1 * 200.0, b);
    assert!((all - 1.0).abs() < 0.01, "plane energy {all} of η");
    assert!(
        inside / all > 0.95,
        "within 1.1 × the disc: {}",
        inside / all
    );
}

/// Check C10 of `lsfm validate` passes: the closed forms, the table against its
/// quadrature, and the vectorial film total against the geometric one (uniform sheet).
#[test]
fn check_c10_passes() {
    for r in checks_diffraction::check_diffraction(Effort::new(true)) {
        println!(
            "{} expected {:.6e} measured {:.6e} tolerance {:.2e}",
            r.check, r.expected, r.measured, r.tolerance
        );
        assert!(r.pass, "{r:?}");
    }
}

/// Under a Gaussian sheet too (the depth pdf of eq. (79) is then half logistic, half
/// uniform), the film total of both diffraction models equals the geometric model's
/// within 4.5 standard errors, estimated from 16 seeds (with 15 degrees of freedom a false
/// alarm has p ≈ 4 × 10⁻⁴).
#[test]
fn gaussian_sheet_totals_equal_the_geometric_totals() {
    let totals = |psf: &str| -> Vec<f64> {
        (0..16)
            .map(|seed| {
                let mut j = checks_diffraction::cube_job(psf, seed, 16);
                set(&mut j, "/sheet/profile", json!("gaussian"));
                let p = checks::prepare(&j);
                let r =
                    lsfm::render::render_section(&p.scene, 0, &lsfm::render::Control::default())
                        .unwrap();
                r.channels[0].detected_photoelectrons
            })
            .collect()
    };
    let (g, g_se) = checks::mean_sem(&totals("geometric"));
    for psf in ["scalar", "vectorial"] {
        let (d, d_se) = checks::mean_sem(&totals(psf));
        let se = (g_se * g_se + d_se * d_se).sqrt();
        println!("{psf}: {d} ± {d_se} vs {g} ± {g_se}");
        assert!(
            (d - g).abs() < 4.5 * se,
            "{psf}: {d} ± {d_se} vs {g} ± {g_se}"
        );
    }
}

/// The rendered image of a dye edge (the half-space x < 0, filling a thin sheet) at one
/// emission wavelength follows the edge-spread function of the table's PSF: the fraction
/// of each plane's energy with δx < −x, averaged over the sheet's depths and the pixel.
/// Per column the image is averaged over its rows, and the tolerance is 4 standard errors
/// of that mean (from the rows' scatter) plus 0.3 % for the table's interpolation.
#[test]
fn rendered_edge_follows_the_psf_edge_spread_function() {
    let (na, n, lambda) = (0.5, 1.33, 520.0);
    let mut j = minimal_job();
    set(
        &mut j,
        "/dyes",
        json!([{ "name": "line520", "extinction_coefficient": 50000,
        "quantum_yield": 0.5, "excitation": [[350, 1.0], [800, 1.0]],
        "emission": [[519, 0.0], [520, 1.0], [521, 0.0]] }]),
    );
    set(&mut j, "/specimen/voxel_size_um", json!(0.125));
    set(&mut j, "/specimen/size_um", json!([16, 16, 1]));
    set(
        &mut j,
        "/specimen/objects",
        json!([{ "type": "box", "center_um": [-4, 0, 0],
        "size_um": [8, 16, 1], "dye": "line520", "concentration_uM": 1.0 }]),
    );
    set(&mut j, "/sheet/thickness_um", json!(0.5));
    set(
        &mut j,
        "/objective",
        json!({ "na": na, "immersion_index": n, "magnification": 104,
        "pixel_pitch_um": 6.5, "pixels": [64, 16], "psf": "scalar" }),
    );
    set(&mut j, "/stack/z_um", json!([0.0]));
    set(&mut j, "/sampling/samples_per_pixel", json!(512));
    let dir = scratch("psf-edge");
    let job = dir.join("job.json");
    std::fs::write(&job, j.to_string()).unwrap();
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .args([
            "render",
            job.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = exr_channel(&out, 0, "GFP");
    let (w, h) = (64usize, 16usize);
    let col = |c: usize| -> (f64, f64) {
        let v: Vec<f64> = (0..h).map(|r| img[r * w + c] as f64).collect();
        let m = v.iter().sum::<f64>() / h as f64;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (h - 1) as f64;
        (m, (var / h as f64).sqrt())
    };
    // the plateau far inside the dye (x < −1.5 µm: columns 0..7 at 0.0625 µm from x = −2)
    let plateau: f64 = (0..8).map(|c| col(c).0).sum::<f64>() / 8.0;
    let s = na / n;
    let k = 2.0 * PI * n / (lambda * 1e-3);
    let t = PsfTable::build(PsfModel::Scalar, s, k * 0.3);
    // the edge-spread function at image x, averaged over depths in ±0.25 µm
    let esf = |x: f64| -> f64 {
        let mut acc = 0.0;
        let planes = 9;
        for p in 0..planes {
            let z = -0.25 + 0.5 * (p as f64 + 0.5) / planes as f64;
            let b = k * z.abs();
            let (mut inside, mut all) = (0.0, 0.0);
            let da = 0.05;
            for i in 0..4000 {
                let a = (i as f64 + 0.5) * da;
                let e = a * t.density(a, b);
                let rho = a / k;
                all += e;
                inside += e * if rho <= x.abs() {
                    if x < 0.0 {
                        1.0
                    } else {
                        0.0
                    }
                } else {
                    (x / rho).acos() / PI
                };
            }
            acc += inside / all;
        }
        acc / planes as f64
    };
    let pixel = |c: usize| {
        let x0 = -2.0 + c as f64 * 0.0625;
        (0..8)
            .map(|i| esf(x0 + 0.0625 * (i as f64 + 0.5) / 8.0))
            .sum::<f64>()
            / 8.0
    };
    // the plateau's columns miss the PSF's tail past the edge too (about 2 % at 1.5 µm)
    let plateau_want = (0..8).map(pixel).sum::<f64>() / 8.0;
    let mut worst: f64 = 0.0;
    for c in 8..56 {
        let x0 = -2.0 + c as f64 * 0.0625;
        let want = pixel(c) / plateau_want;
        let (m, se) = col(c);
        let got = m / plateau;
        let tol = 4.0 * se / plateau + 0.003;
        worst = worst.max((got - want).abs() / tol);
        assert!(
            (got - want).abs() < tol,
            "column {c} (x {x0:.3} µm): {got:.4} vs {want:.4} ± {tol:.4}"
        );
    }
    println!("worst deviation {worst:.2} of the tolerance");
}

/// Bad input: an unknown model is refused at `objective.psf` naming the models; a sheet
/// whose support is too deep for a table is refused by `lsfm check` (exit 2) at
/// `objective.psf` with the table's size, the limit and the sheet's reach.
#[test]
fn bad_psf_input_is_refused_naming_the_path() {
    let mut j = minimal_job();
    set(&mut j, "/objective/psf", json!("wave"));
    sole_issue(
        &j,
        "objective.psf",
        &["wave", "geometric", "scalar", "vectorial"],
    );

    let mut j = minimal_job();
    set(&mut j, "/objective/psf", json!("vectorial"));
    set(&mut j, "/objective/na", json!(1.0));
    set(&mut j, "/objective/immersion_index", json!(1.33));
    set(&mut j, "/specimen/size_um", json!([8, 6, 200]));
    set(&mut j, "/sheet/profile", json!("gaussian"));
    set(&mut j, "/sheet/thickness_um", json!(60.0));
    let dir = scratch("psf-too-deep");
    std::fs::write(dir.join("job.json"), j.to_string()).unwrap();
    let o = run_lsfm(&["check", "job.json"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_no_panic(&err);
    for f in [
        "objective.psf:",
        "planes",
        "at most 4e9",
        "µm about the focal plane",
        "\"geometric\"",
    ] {
        assert!(err.contains(f), "{err} does not say {f:?}");
    }
}

/// `lsfm psf` writes the effective PSF as an OME-TIFF with its physical sizes: an odd
/// cube centred on the emitter, symmetric under x ↔ y, whose in-focus plane holds the
/// collection efficiency (no filter, ideal camera) less the tail past the window (≤ 5 %),
/// with the FWHMs summary.json would report.
#[test]
fn psf_command_writes_the_effective_psf() {
    let mut j = minimal_job();
    set(
        &mut j,
        "/objective",
        json!({ "na": 0.8, "immersion_index": 1.33, "magnification": 40,
        "pixel_pitch_um": 6.0, "pixels": [16, 16], "psf": "vectorial" }),
    );
    set(
        &mut j,
        "/stack",
        json!({ "start_um": 0.0, "step_um": 0.2, "count": 3 }),
    );
    let dir = scratch("psf-export");
    std::fs::write(dir.join("job.json"), j.to_string()).unwrap();
    let o = run_lsfm(&["psf", "job.json", "--out", "psf"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("psf/psf.json")).unwrap()).unwrap();
    let size: Vec<usize> = s["size"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as usize)
        .collect();
    assert!(size.iter().all(|n| n % 2 == 1), "{size:?}");
    let t = crate::specimen_ometiff::read(&dir.join("psf/psf.ome.tif"));
    assert_eq!(t.dims, (size[0] as u32, size[1] as u32));
    assert_eq!(t.planes.len(), size[2]);
    let px = crate::specimen_ometiff::attr(&t.xml, "Pixels", "PhysicalSizeX")
        .parse::<f64>()
        .unwrap();
    let pz = crate::specimen_ometiff::attr(&t.xml, "Pixels", "PhysicalSizeZ")
        .parse::<f64>()
        .unwrap();
    assert!(
        (px - 0.15).abs() < 1e-9 && (pz - 0.2).abs() < 1e-9,
        "{px} {pz}"
    );
    let focus = match &t.planes[size[2] / 2] {
        tiff::decoder::DecodingResult::F32(v) => v.clone(),
        _ => panic!("float planes"),
    };
    let n = size[0];
    let c = n / 2;
    let peak = focus.iter().cloned().fold(0.0, f32::max);
    assert_eq!(focus[c * n + c], peak);
    for r in 0..n {
        for q in 0..n {
            let (a, b) = (focus[r * n + q], focus[q * n + r]);
            assert!((a - b).abs() <= 1e-5 * peak, "({r}, {q}): {a} vs {b}");
        }
    }
    let sum: f64 = focus.iter().map(|&v| v as f64).sum();
    let eta = (1.0 - (1.0 - (0.8f64 / 1.33).powi(2)).sqrt()) / 2.0;
    assert!(
        sum <= eta * 1.001 && sum >= 0.95 * eta,
        "in focus {sum} of η = {eta}"
    );
    let lateral = s["channels"][0]["lateral_fwhm_um"].as_f64().unwrap();
    assert!(
        (lateral - 0.51 * 0.52 / 0.8).abs() < 0.1 * lateral,
        "lateral FWHM {lateral}"
    );
}

#[test]
fn psf_command_takes_its_plane_spacing_from_the_flag() {
    // --z-step-um overrides the stack's 10 µm step: the planes are 0.1 µm apart, and the
    // in-focus plane (b = 0) is the default export's to the quadrature's rounding (its
    // node count follows the table's reach, which the step changes) over the smaller
    // export's field (the lateral field follows the reach too)
    let mut j = minimal_job();
    set(
        &mut j,
        "/objective",
        json!({ "na": 0.8, "immersion_index": 1.33, "magnification": 40,
        "pixel_pitch_um": 6.0, "pixels": [16, 16], "psf": "scalar" }),
    );
    set(
        &mut j,
        "/stack",
        json!({ "start_um": 0.0, "step_um": 10.0, "count": 2 }),
    );
    let dir = scratch("psf-export-step");
    std::fs::write(dir.join("job.json"), j.to_string()).unwrap();
    let focus_of = |args: &[&str], out: &str| {
        let mut all = vec!["psf", "job.json", "--out", out];
        all.extend_from_slice(args);
        let o = run_lsfm(&all, &dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let t = crate::specimen_ometiff::read(&dir.join(out).join("psf.ome.tif"));
        let pz = crate::specimen_ometiff::attr(&t.xml, "Pixels", "PhysicalSizeZ")
            .parse::<f64>()
            .unwrap();
        let mid = t.planes.len() / 2;
        match &t.planes[mid] {
            tiff::decoder::DecodingResult::F32(v) => (pz, t.planes.len(), v.clone()),
            _ => panic!("float planes"),
        }
    };
    let (pz0, n0, f0) = focus_of(&[], "a");
    let (pz1, n1, f1) = focus_of(&["--z-step-um", "0.1"], "b");
    assert!(
        (pz0 - 10.0).abs() < 1e-9 && (pz1 - 0.1).abs() < 1e-9,
        "{pz0} {pz1}"
    );
    assert!(n1 > n0, "{n1} planes at 0.1 µm against {n0} at 10 µm");
    let peak = f0.iter().cloned().fold(0.0, f32::max);
    let side = |f: &[f32]| (f.len() as f64).sqrt().round() as usize;
    let (s0, s1) = (side(&f0), side(&f1));
    assert!(
        s0 * s0 == f0.len() && s1 * s1 == f1.len() && s1 <= s0,
        "{s0} {s1}"
    );
    let off = (s0 - s1) / 2;
    for r in 0..s1 {
        for q in 0..s1 {
            let (a, b) = (f0[(r + off) * s0 + q + off], f1[r * s1 + q]);
            assert!((a - b).abs() <= 1e-5 * peak, "({r}, {q}): {a} vs {b}");
        }
    }
    for bad in ["0", "-1", "nan", "1000", "x"] {
        let o = run_lsfm(&["psf", "job.json", "--out", "c", "--z-step-um", bad], &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains("--z-step-um"), "{bad}: {err}");
    }
}
