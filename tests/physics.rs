//! The checks C1–C8 of docs/physics.md §12, asserted: each runs the same code as
//! `lsfm validate --quick` (its scenes go through the job spec like a user's), with
//! tolerances set from the Monte Carlo error each check measures over independent seeds
//! (see src/commands/checks.rs).

use lsfm::commands::checks::{self, CheckResult, Effort};

fn assert_all(rows: Vec<CheckResult>) {
    assert!(!rows.is_empty());
    for r in &rows {
        println!(
            "{:<48} expected {:.6e} measured {:.6e} rel.error {:.2e} tolerance {:.2e} {}",
            r.check, r.expected, r.measured, r.rel_error, r.tolerance, r.note
        );
    }
    for r in &rows {
        assert!(
            r.pass,
            "{} failed: expected {}, measured {} ({})",
            r.check, r.expected, r.measured, r.note
        );
    }
}

fn quick() -> Effort {
    Effort::new(true)
}

#[test]
fn brightness_matches_fbe_both_sides_and_is_linear() {
    assert_all(checks::check_brightness(quick()));
}

#[test]
fn unfiltered_film_spectrum_matches_emission_spectrum() {
    assert_all(checks::check_spectrum(quick()));
}

#[test]
fn defocused_bead_images_as_disc_of_radius_dz_tan_theta() {
    assert_all(checks::check_defocus(quick()));
}

#[test]
fn layer_scan_reproduces_sheet_profile_and_thicker_sheet_blurs_more() {
    assert_all(checks::check_sheet_profile(quick()));
}

#[test]
fn emitted_photons_match_quadrature_and_film_total_matches_collection() {
    assert_all(checks::check_energy(quick()));
}

#[test]
fn error_falls_as_inverse_sqrt_of_samples() {
    assert_all(checks::check_convergence(quick()));
}

#[test]
fn same_seed_gives_same_exr_bytes_for_1_and_2_threads() {
    assert_all(checks::check_determinism(quick()));
}

#[test]
fn a_check_can_fail_brightness_against_a_wrong_expectation() {
    // The verdict `lsfm validate` gives (checks::brightness_row) on real renders: it passes
    // against F_det, and fails against F_det with φ doubled, 2 % off, or on a dark film.
    let photons = 1e12;
    let totals: Vec<f64> = (1..=4)
        .map(|seed| {
            let p = checks::prepare(&checks::brightness_job("+z", photons, seed, 4));
            let r = lsfm::render::render_section(&p.scene, 0, &lsfm::render::Control::default())
                .unwrap();
            r.channels[0].detected_photoelectrons
        })
        .collect();
    let p = checks::prepare(&checks::brightness_job("+z", photons, 1, 4));
    let f_det = checks::brightness_expected(&p, photons);
    let right = checks::brightness_row("+z", &totals, f_det, 4);
    assert!(right.pass, "{right:?}");
    for wrong in [2.0 * f_det, 1.02 * f_det] {
        let r = checks::brightness_row("+z", &totals, wrong, 4);
        assert!(!r.pass, "passed against {wrong} (F_det {f_det}): {r:?}");
    }
    let dark = checks::brightness_row("+z", &[0.0; 4], f_det, 4);
    assert!(!dark.pass && dark.rel_error == 1.0, "{dark:?}");
}

#[test]
fn c8_camera_models() {
    assert_all(checks::check_camera(quick()));
}

#[test]
fn c9_saturation_and_bleaching() {
    assert_all(checks::check_photophysics(quick()));
}

#[test]
fn two_sided_and_pivoted_sheets_match_their_closed_forms() {
    assert_all(lsfm::commands::checks_sheets::check_sheets(quick()));
}
