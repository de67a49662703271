//! `lsfm render --resume` keeps the sections an interrupted run finished and renders only the
//! missing ones, giving the same bytes as an uninterrupted run; a directory holding another
//! job is refused.

use std::process::Command;

fn job(spp: u32) -> String {
    format!(
        r#"{{ "version": 1, "name": "resume", "seed": 3,
  "specimen": {{ "voxel_size_um": 0.5, "size_um": [16, 16, 16],
                "objects": [{{ "type": "sphere", "center_um": [1, 1, 0], "radius_um": 4, "dye": "EGFP", "concentration_uM": 2 }}] }},
  "sheet": {{ "thickness_um": 2 }},
  "objective": {{ "na": 0.5, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [24, 24] }},
  "channels": [{{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }}],
  "stack": {{ "start_um": -2, "step_um": 1, "count": 5 }},
  "sampling": {{ "samples_per_pixel": {spp} }} }}"#
    )
}

fn render(job_path: &std::path::Path, out: &std::path::Path, resume: bool) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lsfm"));
    c.arg("render").arg(job_path).arg("--out").arg(out);
    if resume {
        c.arg("--resume");
    }
    c.output().expect("run lsfm")
}

#[test]
fn resume_renders_only_missing_sections_and_matches_an_uninterrupted_run() {
    let tmp = std::env::temp_dir().join(format!("lsfm-resume-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let jp = tmp.join("job.json");
    std::fs::write(&jp, job(16)).unwrap();
    let (full, part) = (tmp.join("full"), tmp.join("part"));
    assert!(render(&jp, &full, false).status.success());
    assert!(render(&jp, &part, false).status.success());
    // simulate an interruption: sections 2 and 4 lost
    for k in [2, 4] {
        std::fs::remove_file(part.join(format!("section-{k:04}.exr"))).unwrap();
    }
    let keep = std::fs::metadata(part.join("section-0001.exr"))
        .unwrap()
        .modified()
        .unwrap();
    let out = render(&jp, &part, true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    // only the two missing sections were rendered again
    assert_eq!(stdout.matches("section ").count(), 2, "{stdout}");
    assert_eq!(
        std::fs::metadata(part.join("section-0001.exr"))
            .unwrap()
            .modified()
            .unwrap(),
        keep
    );
    for k in 0..5 {
        let name = format!("section-{k:04}.exr");
        assert_eq!(
            std::fs::read(full.join(&name)).unwrap(),
            std::fs::read(part.join(&name)).unwrap(),
            "{name}"
        );
    }
    // the spectra too: byte for byte, the restored sections' values round-trip exactly
    assert!(
        std::fs::read(full.join("spectra.json")).unwrap()
            == std::fs::read(part.join("spectra.json")).unwrap(),
        "spectra.json differs after a resume"
    );
    // another job into the same directory is refused
    std::fs::write(&jp, job(8)).unwrap();
    let out = render(&jp, &part, true);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("different job"));
    let _ = std::fs::remove_dir_all(&tmp);
}
