//! The job spec contract (docs/jobspec.md): bad specs are refused before any rendering, every
//! error names the JSON path of the field with the expected range and the value given,
//! defaults are written out in job.json, and files a spec names resolve inside the job's
//! data directory.

use crate::common;

use common::{
    assert_no_panic, issues, minimal_job, read_json, remove, run_lsfm, scratch, set, sole_issue,
};
use lsfm::files::DataDir;
use lsfm::job;
use lsfm::render::Control;
use lsfm::spec::{self, Limits};
use serde_json::{json, Value};
use std::path::Path;

fn with(pointer: &str, v: Value) -> Value {
    let mut j = minimal_job();
    set(&mut j, pointer, v);
    j
}

#[test]
fn minimal_job_is_valid() {
    // every other test here breaks exactly one thing of this job
    let s = spec::load(&minimal_job().to_string(), &Limits::default()).expect("valid");
    assert_eq!(s.version, 1);
    job::prepare(
        &minimal_job().to_string(),
        &Limits::default(),
        &DataDir::confined("."),
    )
    .expect("builds");
}

/// The example job of docs/jobspec.md §2, verbatim: the contract's own example must be valid.
const JOBSPEC_EXAMPLE: &str = r#"{
  "version": 1,
  "name": "gfp-beads",
  "seed": 7,
  "specimen": {
    "voxel_size_um": 0.5,
    "size_um": [100, 100, 100],
    "origin_um": [-50, -50, -50],
    "medium": { "refractive_index": 1.33, "absorption_per_um": 0.0,
                "scattering_per_um": 0.0, "anisotropy": 0.9 },
    "objects": [
      { "type": "box", "center_um": [0, 0, 0], "size_um": [2, 2, 2],
        "dye": "EGFP", "concentration_uM": 1.0, "label": 1 },
      { "type": "sphere", "center_um": [10, 0, 0], "radius_um": 5,
        "dye": "mCherry", "concentration_uM": 2.0, "label": 2 },
      { "type": "beads", "count": 200, "radius_um": 0.1, "dye": "EGFP",
        "concentration_uM": 10.0, "seed": 3 }
    ]
  },
  "dyes": [
    { "name": "flat-test-dye", "extinction_coefficient": 50000,
      "quantum_yield": 0.5,
      "excitation": [[350, 1.0], [800, 1.0]],
      "emission": [[500, 0.0], [520, 1.0], [540, 0.0]] }
  ],
  "sheet": { "profile": "uniform", "thickness_um": 5.0, "height_um": 200.0,
             "from": "-x" },
  "objective": { "na": 0.5, "immersion_index": 1.33, "magnification": 10,
                 "pixel_pitch_um": 6.5, "pixels": [512, 512],
                 "side": "+z", "focus_offset_um": 0.0 },
  "channels": [
    { "name": "GFP", "excitation_nm": 488, "power_w": 0.01,
      "filter": { "bandpass_nm": [525, 50] } }
  ],
  "exposure_s": 0.01,
  "stack": { "start_um": -10.0, "step_um": 1.0, "count": 21 },
  "sampling": { "samples_per_pixel": 32 },
  "outputs": { "exr": true, "png": true, "spectra": true }
}
"#;

#[test]
fn jobspec_example_is_valid_and_keeps_its_values() {
    let p = job::prepare(JOBSPEC_EXAMPLE, &Limits::default(), &DataDir::confined("."))
        .unwrap_or_else(|e| panic!("docs/jobspec.md example: {e}"));
    assert_eq!(p.spec.name, "gfp-beads");
    assert_eq!(p.scene.sections_z.len(), 21);
    assert_eq!(p.scene.sections_z[20], 10.0);
    // the scene holds the dyes its objects use (the beads share EGFP; flat-test-dye is
    // defined but unused)
    let names: Vec<&str> = p.scene.dyes.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["EGFP", "mCherry"]);
    // 0.01 W for 0.01 s at 488 nm: N = P t λ / (h c) = 2.456649e14 photons
    // (docs/physics.md, eq. (3))
    let n = p.scene.channels[0].photons;
    assert!((n / 2.456649e14 - 1.0).abs() < 1e-6, "{n}");
}

#[test]
fn unknown_top_level_field_is_rejected_with_path() {
    sole_issue(
        &with("/colour", json!("green")),
        "colour",
        &["unknown field"],
    );
}

#[test]
fn unknown_nested_field_is_rejected_with_path() {
    sole_issue(
        &with("/sheet/thicknes_um", json!(5)),
        "sheet.thicknes_um",
        &["unknown field", "thickness_um"], // names the field it may have meant
    );
    sole_issue(
        &with(
            "/specimen/medium",
            json!({ "refractive_index": 1.4, "colour": 1 }),
        ),
        "specimen.medium.colour",
        &["unknown field"],
    );
}

#[test]
fn unknown_field_inside_an_object_is_rejected_with_path() {
    // objects are tagged by "type": the path must still reach the unknown field
    sole_issue(
        &with("/specimen/objects/0/radius_um", json!(1.0)),
        "specimen.objects[0].radius_um",
        &["unknown field"],
    );
}

#[test]
fn unknown_object_type_and_filter_kind_are_rejected_with_path() {
    sole_issue(
        &with("/specimen/objects/0/type", json!("cube")),
        "specimen.objects[0].type",
        &["cube", "box", "sphere"],
    );
    sole_issue(
        &with("/channels/0/filter", json!({ "bandpas_nm": [525, 50] })),
        "channels[0].filter",
        &["bandpas_nm", "bandpass_nm"],
    );
}

#[test]
fn wrong_type_is_rejected_with_path() {
    sole_issue(
        &with("/specimen/voxel_size_um", json!("half")),
        "specimen.voxel_size_um",
        &["invalid type", "half"],
    );
    sole_issue(
        &with("/objective/pixels", json!([8.5, 6])),
        "objective.pixels[0]",
        &["invalid type"],
    );
    // inside a tagged object serde cannot track the field, but the path names the object
    // and the message the offending value
    let i = issues(&with("/specimen/objects/0/size_um", json!([2, "x", 2])));
    assert_eq!(i.len(), 1);
    assert!(i[0].path.starts_with("specimen.objects[0]"), "{i:?}");
    assert!(i[0].message.contains("invalid type") && i[0].message.contains("\"x\""));
    sole_issue(
        &with("/sampling/samples_per_pixel", json!(-4)),
        "sampling.samples_per_pixel",
        &["-4"],
    );
}

#[test]
fn missing_required_field_is_rejected_with_its_name() {
    for (pointer, parent, field) in [
        ("/sampling", "", "sampling"),
        ("/stack", "", "stack"),
        ("/version", "", "version"),
        ("/specimen/voxel_size_um", "specimen", "voxel_size_um"),
        ("/objective/na", "objective", "na"),
        ("/channels/0/excitation_nm", "channels[0]", "excitation_nm"),
    ] {
        let mut j = minimal_job();
        remove(&mut j, pointer);
        sole_issue(&j, parent, &["missing field", field]);
    }
    // sheet.thickness_um is required by the profile (not by a Bessel sheet): the range
    // checks name it at its own path
    let mut j = minimal_job();
    remove(&mut j, "/sheet/thickness_um");
    sole_issue(&j, "sheet.thickness_um", &["is required", "uniform"]);
}

#[test]
fn zero_or_negative_sizes_are_rejected_with_path_range_and_value() {
    let sphere = json!({ "type": "sphere", "center_um": [0, 0, 0], "radius_um": -1,
                         "dye": "EGFP", "concentration_uM": 1 });
    let beads = json!({ "type": "beads", "count": 3, "radius_um": 0,
                        "dye": "EGFP", "concentration_uM": 1 });
    let layer = json!({ "type": "layer", "z_um": 0, "thickness_um": -0.5,
                        "dye": "EGFP", "concentration_uM": 1 });
    for (pointer, v, path, got) in [
        (
            "/specimen/voxel_size_um",
            json!(0),
            "specimen.voxel_size_um",
            "got 0",
        ),
        (
            "/specimen/voxel_size_um",
            json!(-0.5),
            "specimen.voxel_size_um",
            "got -0.5",
        ),
        (
            "/specimen/size_um",
            json!([8, 0, 4]),
            "specimen.size_um[1]",
            "got 0",
        ),
        (
            "/specimen/size_um",
            json!([8, 6, -4]),
            "specimen.size_um[2]",
            "got -4",
        ),
        (
            "/sheet/thickness_um",
            json!(-5),
            "sheet.thickness_um",
            "got -5",
        ),
        (
            "/sheet/thickness_um",
            json!(0),
            "sheet.thickness_um",
            "got 0",
        ),
        (
            "/specimen/objects/0/size_um",
            json!([2, 2, 0]),
            "specimen.objects[0].size_um[2]",
            "got 0",
        ),
        (
            "/specimen/objects/0",
            sphere,
            "specimen.objects[0].radius_um",
            "got -1",
        ),
        (
            "/specimen/objects/0",
            beads,
            "specimen.objects[0].radius_um",
            "got 0",
        ),
        (
            "/specimen/objects/0",
            layer,
            "specimen.objects[0].thickness_um",
            "got -0.5",
        ),
        (
            "/objective/pixel_pitch_um",
            json!(0),
            "objective.pixel_pitch_um",
            "got 0",
        ),
        (
            "/objective/magnification",
            json!(-10),
            "objective.magnification",
            "got -10",
        ),
    ] {
        sole_issue(&with(pointer, v), path, &["must be > 0", got]);
    }
    sole_issue(
        &with("/objective/pixels", json!([0, 6])),
        "objective.pixels[0]",
        &["must be within 1–", "got 0"],
    );
}

#[test]
fn object_label_and_concentration_out_of_range_are_rejected() {
    sole_issue(
        &with("/specimen/objects/0/label", json!(0)),
        "specimen.objects[0].label",
        &["1–16777215", "got 0"],
    );
    sole_issue(
        &with("/specimen/objects/0/label", json!(1 << 24)),
        "specimen.objects[0].label",
        &["got 16777216"],
    );
    sole_issue(
        &with("/specimen/objects/0/concentration_uM", json!(-1)),
        "specimen.objects[0].concentration_uM",
        &["≥ 0", "got -1"],
    );
}

#[test]
fn na_at_or_above_immersion_index_is_rejected() {
    let mut j = minimal_job();
    set(&mut j, "/objective/immersion_index", json!(1.33));
    set(&mut j, "/objective/na", json!(1.33));
    sole_issue(&j, "objective.na", &["1.33", "got 1.33"]);
    set(&mut j, "/objective/na", json!(1.4));
    sole_issue(&j, "objective.na", &["immersion_index", "got 1.4"]);
    // the default immersion is water (1.33)
    sole_issue(
        &with("/objective/na", json!(1.35)),
        "objective.na",
        &["got 1.35"],
    );
    set(&mut j, "/objective/na", json!(1.32));
    spec::load(&j.to_string(), &Limits::default()).expect("NA just below n is fine");
}

#[test]
fn excitation_wavelength_outside_350_to_800_nm_is_rejected() {
    for nm in [349.0, 801.0, 900.0, -488.0] {
        sole_issue(
            &with("/channels/0/excitation_nm", json!(nm)),
            "channels[0].excitation_nm",
            &["350", "800", &format!("got {nm}")],
        );
    }
    for nm in [350.0, 800.0] {
        spec::load(
            &with("/channels/0/excitation_nm", json!(nm)).to_string(),
            &Limits::default(),
        )
        .expect("the ends of the range are allowed");
    }
}

#[test]
fn filter_out_of_range_is_rejected_with_path() {
    for (filter, path, frags) in [
        (
            json!({ "bandpass_nm": [900, 50] }),
            "channels[0].filter.bandpass_nm[0]",
            vec!["350", "800", "got 900"],
        ),
        (
            json!({ "bandpass_nm": [525, 0] }),
            "channels[0].filter.bandpass_nm[1]",
            vec!["must be > 0", "got 0"],
        ),
        (
            json!({ "longpass_nm": 200 }),
            "channels[0].filter.longpass_nm",
            vec!["350", "800", "got 200"],
        ),
        (
            json!({ "tabulated": [[500, 0.5], [600, 1.5]] }),
            "channels[0].filter.tabulated[1][1]",
            vec!["0–1", "got 1.5"],
        ),
        (
            json!({ "tabulated": [[600, 0.5], [500, 0.5]] }),
            "channels[0].filter.tabulated[1][0]",
            vec!["increase", "got 500"],
        ),
    ] {
        sole_issue(
            &with("/channels/0/filter", filter),
            path,
            &frags.iter().map(|s| &**s).collect::<Vec<_>>(),
        );
    }
    sole_issue(
        &with(
            "/camera",
            json!({ "qe": { "tabulated": [[400, 0.9], [700, -0.1]] } }),
        ),
        "camera.qe.tabulated[1][1]",
        &["got -0.1"],
    );
}

#[test]
fn empty_stack_is_rejected() {
    sole_issue(
        &with("/stack", json!({ "start_um": 0, "step_um": 1, "count": 0 })),
        "stack.count",
        &["≥ 1", "got 0"],
    );
    sole_issue(
        &with("/stack", json!({ "z_um": [] })),
        "stack.z_um",
        &["empty"],
    );
    sole_issue(
        &with(
            "/stack",
            json!({ "z_um": [0], "start_um": 0, "step_um": 1, "count": 2 }),
        ),
        "stack",
        &["not both"],
    );
}

#[test]
fn dye_that_does_not_exist_is_rejected_with_path() {
    sole_issue(
        &with("/specimen/objects/0/dye", json!("NoSuchDye")),
        "specimen.objects[0].dye",
        &["NoSuchDye"],
    );
    // names are case-insensitive and aliases work
    for name in ["egfp", "GFP", "alexa488", "MCHERRY"] {
        spec::load(
            &with("/specimen/objects/0/dye", json!(name)).to_string(),
            &Limits::default(),
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn duplicate_channel_names_are_rejected() {
    let mut j = minimal_job();
    let ch = j["channels"][0].clone();
    j["channels"].as_array_mut().unwrap().push(ch);
    sole_issue(&j, "channels[1].name", &["twice", "GFP"]);
}

#[test]
fn light_given_as_power_needs_exposure_and_not_both() {
    let mut j = minimal_job();
    remove(&mut j, "/channels/0/photons");
    set(&mut j, "/channels/0/power_w", json!(0.01));
    sole_issue(&j, "exposure_s", &["required", "channels[0].power_w"]);
    set(&mut j, "/exposure_s", json!(0.01));
    spec::load(&j.to_string(), &Limits::default()).expect("power with exposure is fine");
    set(&mut j, "/channels/0/photons", json!(1e10));
    sole_issue(&j, "channels[0]", &["not both"]);
    let mut j = minimal_job();
    remove(&mut j, "/channels/0/photons");
    sole_issue(&j, "channels[0]", &["power_w", "photons"]);
    sole_issue(
        &with("/channels/0/photons", json!(-1e10)),
        "channels[0].photons",
        &["must be > 0", "got -10000000000"],
    );
}

#[test]
fn zero_samples_per_pixel_is_rejected() {
    sole_issue(
        &with("/sampling/samples_per_pixel", json!(0)),
        "sampling.samples_per_pixel",
        &["must be within 1–", "got 0"],
    );
}

#[test]
fn version_other_than_1_is_rejected() {
    sole_issue(
        &with("/version", json!(2)),
        "version",
        &["must be 1", "got 2"],
    );
}

#[test]
fn bad_json_syntax_is_a_syntax_error() {
    let e = spec::load("{\"version\": 1,", &Limits::default()).unwrap_err();
    assert!(e.is_syntax(), "{e}");
    let e = spec::parse("{\"version\": 1 \"name\": 2}").unwrap_err();
    assert!(e.is_syntax(), "{e}");
    assert!(e.to_string().contains("line 1"), "says where: {e}");
    // a well-formed document of the wrong shape is not a syntax error
    let e = spec::load(&with("/colour", json!(1)).to_string(), &Limits::default()).unwrap_err();
    assert!(!e.is_syntax(), "{e}");
    let e = spec::load(&with("/version", json!(2)).to_string(), &Limits::default()).unwrap_err();
    assert!(!e.is_syntax(), "{e}");
}

#[test]
fn several_errors_are_reported_at_once() {
    let mut j = minimal_job();
    set(&mut j, "/sheet/thickness_um", json!(-5));
    set(&mut j, "/channels/0/excitation_nm", json!(900));
    set(&mut j, "/specimen/objects/0/dye", json!("NoSuchDye"));
    set(&mut j, "/sampling/samples_per_pixel", json!(0));
    let all = issues(&j);
    let paths: Vec<&str> = all.iter().map(|i| i.path.as_str()).collect();
    for p in [
        "sheet.thickness_um",
        "channels[0].excitation_nm",
        "specimen.objects[0].dye",
        "sampling.samples_per_pixel",
    ] {
        assert!(paths.contains(&p), "{p} missing from {all:?}");
    }
    assert_eq!(all.len(), 4, "{all:?}");
    // and the error's one-line form lists them all
    let text = spec::load(&j.to_string(), &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("sheet.thickness_um: must be > 0, got -5"),
        "{text}"
    );
}

#[test]
fn limits_refuse_oversized_jobs_with_path() {
    let limits = Limits {
        max_voxels: 100,
        ..Limits::default()
    };
    let e = spec::load(&minimal_job().to_string(), &limits).unwrap_err();
    let all = e.issues();
    assert_eq!(all.len(), 1, "{all:?}");
    assert_eq!(all[0].path, "specimen");
    // 8 × 6 × 4 = 192 voxels
    assert!(all[0].message.contains("1.920e2"), "{all:?}");
    assert!(all[0].message.contains("limit of 100"), "{all:?}");
}

// ---- the command line ----

fn lsfm(args: &[&str], cwd: &Path) -> std::process::Output {
    run_lsfm(args, cwd)
}

#[test]
fn an_unknown_sampler_is_refused_naming_the_choices_and_the_value() {
    sole_issue(
        &with("/sampling/sampler", json!("halton")),
        "sampling.sampler",
        &["halton", "independent", "sobol"],
    );
    for good in ["independent", "sobol"] {
        let s = spec::load(
            &with("/sampling/sampler", json!(good)).to_string(),
            &Limits::default(),
        )
        .expect("valid");
        assert_eq!(serde_json::to_value(s.sampling.sampler).unwrap(), good);
    }
}

#[test]
fn a_target_noise_outside_0_to_1_is_refused_with_the_range_and_value() {
    for (v, got) in [
        (json!(0.0), "got 0"),
        (json!(-0.1), "got -0.1"),
        (json!(1.0), "got 1"),
        (json!(1.5), "got 1.5"),
    ] {
        sole_issue(
            &with("/sampling/target_relative_noise", v),
            "sampling.target_relative_noise",
            &["> 0", "< 1", got],
        );
    }
    sole_issue(
        &with("/sampling/target_relative_noise", json!("low")),
        "sampling.target_relative_noise",
        &["invalid type", "low"],
    );
    let s = spec::load(
        &with("/sampling/target_relative_noise", json!(0.01)).to_string(),
        &Limits::default(),
    )
    .expect("valid");
    assert_eq!(s.sampling.target_relative_noise, Some(0.01));
}

#[test]
fn cli_render_of_a_bad_sampling_exits_2_naming_the_field() {
    let dir = scratch("cli-bad-sampling");
    let bad = dir.join("bad.json");
    let out = dir.join("out");
    for (pointer, v, says) in [
        (
            "/sampling/target_relative_noise",
            json!(2),
            "sampling.target_relative_noise: must be > 0 and < 1",
        ),
        ("/sampling/sampler", json!("halton"), "sampling.sampler"),
    ] {
        std::fs::write(&bad, with(pointer, v).to_string()).unwrap();
        let o = lsfm(
            &[
                "render",
                bad.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            &dir,
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "stderr:\n{stderr}");
        assert!(stderr.contains(says), "{stderr}");
        assert_no_panic(&stderr);
    }
}

#[test]
fn cli_render_of_a_bad_job_exits_2_naming_the_field() {
    let dir = scratch("cli-bad");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, with("/sheet/thickness_um", json!(-5)).to_string()).unwrap();
    let out = dir.join("out");
    let o = lsfm(
        &[
            "render",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &dir,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr:\n{stderr}");
    assert!(
        stderr.contains("sheet.thickness_um: must be > 0, got -5"),
        "{stderr}"
    );
    assert_no_panic(&stderr);
    assert!(!out.join("section-0000.exr").exists(), "nothing rendered");

    // not JSON at all: the same exit code, a message that says where
    std::fs::write(&bad, "{ \"version\": 1, ").unwrap();
    let o = lsfm(
        &[
            "render",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &dir,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr:\n{stderr}");
    assert!(stderr.contains("line 1"), "{stderr}");
    assert_no_panic(&stderr);

    // a job file that is not there: non-zero, no panic
    let o = lsfm(
        &["render", "no-such-job.json", "--out", out.to_str().unwrap()],
        &dir,
    );
    assert!(!o.status.success());
    assert_no_panic(&String::from_utf8_lossy(&o.stderr));
}

#[test]
fn cli_check_accepts_a_good_job_and_refuses_a_bad_one() {
    let dir = scratch("cli-check");
    let good = dir.join("good.json");
    std::fs::write(&good, minimal_job().to_string()).unwrap();
    let o = lsfm(&["check", good.to_str().unwrap()], &dir);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("valid"));
    let bad = dir.join("bad.json");
    std::fs::write(&bad, with("/objective/na", json!(1.5)).to_string()).unwrap();
    let o = lsfm(&["check", bad.to_str().unwrap()], &dir);
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("objective.na"), "{stderr}");
    assert_no_panic(&stderr);
}

#[test]
fn a_z_list_longer_than_the_section_limit_is_refused() {
    // the limit holds for a list of positions as for start/step/count
    let limits = Limits::service();
    let z: Vec<f64> = (0..=limits.max_sections).map(f64::from).collect();
    let j = with("/stack", json!({ "z_um": z }));
    let e = spec::load(&j.to_string(), &limits).unwrap_err();
    let issues = e.issues();
    assert_eq!(issues.len(), 1, "{issues:?}");
    assert_eq!(issues[0].path, "stack.z_um");
    assert!(
        issues[0]
            .message
            .contains(&format!("≤ {}", limits.max_sections)),
        "{issues:?}"
    );
    assert!(
        issues[0].message.contains(&format!("got {}", z.len())),
        "{issues:?}"
    );
    let ok = with("/stack", json!({ "z_um": z[..z.len() - 1] }));
    spec::load(&ok.to_string(), &limits).expect("exactly the limit is fine");
}

#[test]
fn channel_names_are_what_exr_and_ome_can_hold() {
    // EXR channel names are 8-bit text of at most 255 bytes: non-ASCII names panicked the
    // writer and long ones wrote files OpenEXR cannot open; refused at submission instead
    for bad in [
        "绿色",
        "GFP\u{e9}",
        &"G".repeat(65),
        "",
        " GFP",
        "a/b",
        "tab\there",
    ] {
        let j = with("/channels/0/name", json!(bad));
        sole_issue(&j, "channels[0].name", &["printable ASCII", "1–64"]);
    }
    for good in ["GFP", "mCherry 561", &"G".repeat(64), "ch-1_(488)"] {
        let j = with("/channels/0/name", json!(good));
        spec::load(&j.to_string(), &Limits::default()).unwrap_or_else(|e| panic!("{good}: {e}"));
    }
}

#[test]
fn physically_absurd_amounts_are_refused_with_their_bound() {
    // 1e308 photons rendered infinite pixels and 3e38 µM NaN ones, and both were "done"
    let j = with("/channels/0/photons", json!(1e308));
    sole_issue(&j, "channels[0].photons", &["≤ 1e26", "1e308"]);
    let mut j = with("/channels/0/power_w", json!(1e6));
    j["channels"][0].as_object_mut().unwrap().remove("photons");
    j["exposure_s"] = json!(0.01);
    sole_issue(&j, "channels[0].power_w", &["≤ 1e4 W", "1e6"]);
    let j = with("/specimen/objects/0/concentration_uM", json!(3e38));
    sole_issue(
        &j,
        "specimen.objects[0].concentration_uM",
        &["≤ 1e6", "3e38"],
    );
}

#[test]
fn bytes_after_the_job_document_are_refused() {
    // one JSON document per job: a second document or stray text after it is an error
    // (a syntax error: the service answers 400, `lsfm check` exits 2), not ignored
    let good = minimal_job().to_string();
    assert!(spec::load(&format!("{good}\n  \n"), &Limits::default()).is_ok());
    for tail in ["{}", "x", "\n{\"version\": 1}", "]"] {
        let e = spec::load(&format!("{good}{tail}"), &Limits::default()).unwrap_err();
        assert!(e.is_syntax(), "{tail:?}: {e}");
        assert!(e.to_string().contains("trailing"), "{tail:?}: {e}");
    }
    let dir = scratch("cli-trailing");
    let p = dir.join("two.json");
    std::fs::write(&p, format!("{good}{good}")).unwrap();
    let o = lsfm(&["check", p.to_str().unwrap()], &dir);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

// ---- defaults ----

#[test]
fn defaults_are_written_out_in_job_json() {
    let mut j = minimal_job();
    // a second object without a label, and beads (all beads of one object share a label)
    j["specimen"]["objects"].as_array_mut().unwrap().extend([
        json!({ "type": "sphere", "center_um": [2, 1, 0], "radius_um": 0.8,
                    "dye": "EGFP", "concentration_uM": 1.0, "label": 40 }),
        json!({ "type": "beads", "count": 3, "radius_um": 0.1, "dye": "EGFP",
                    "concentration_uM": 1.0, "seed": 1 }),
    ]);
    let dir = scratch("defaults");
    let mut p =
        job::prepare(&j.to_string(), &Limits::default(), &DataDir::confined(&dir)).expect("valid");
    job::run_to_dir(&mut p, &dir, &Control::default(), false, |_| {}).expect("renders");
    let d = read_json(&dir.join("job.json"));
    assert_eq!(d["name"], "job");
    assert_eq!(d["seed"], 0);
    assert_eq!(d["specimen"]["origin_um"], json!([-4.0, -3.0, -2.0]));
    let m = &d["specimen"]["medium"];
    assert_eq!(m["refractive_index"], 1.33);
    assert_eq!(m["absorption_per_um"], 0.0);
    assert_eq!(m["scattering_per_um"], 0.0);
    let labels: Vec<&Value> = d["specimen"]["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| &o["label"])
        .collect();
    assert_eq!(labels, [&json!(1), &json!(40), &json!(3)]);
    assert_eq!(d["dyes"], json!([]));
    assert_eq!(d["sheet"]["profile"], "uniform");
    assert_eq!(d["sheet"]["from"], "-x");
    assert_eq!(d["sheet"]["height_um"], 6.0, "the specimen's size along y");
    assert!(
        d["sheet"]["waist_x_um"].is_null(),
        "uniform sheet: no waist"
    );
    assert_eq!(d["objective"]["side"], "+z");
    assert_eq!(d["objective"]["focus_offset_um"], 0.0);
    // the sampler is written out (the default: sobol); no target noise unless given
    assert_eq!(d["sampling"]["sampler"], "sobol");
    assert!(d["sampling"].get("target_relative_noise").is_none());
    assert_eq!(
        d["outputs"],
        json!({ "exr": true, "png": true, "spectra": true, "ome_tiff": true, "ome_zarr": true })
    );
    // job.json is itself a valid job that reads back as the same spec
    let again = spec::load(&d.to_string(), &Limits::default()).expect("job.json is valid");
    assert_eq!(again, p.spec);
    // and the files the defaults ask for are there
    for f in [
        "section-0000.exr",
        "section-0000.png",
        "spectra.json",
        "summary.json",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    assert!(dir.join("stack.ome.zarr/zarr.json").is_file());
}

#[test]
fn gaussian_sheet_waist_defaults_to_the_specimen_centre() {
    let mut j = with("/sheet/profile", json!("gaussian"));
    set(&mut j, "/specimen/origin_um", json!([0, 0, 0]));
    let s = spec::load(&j.to_string(), &Limits::default()).unwrap();
    assert_eq!(s.sheet.waist_x_um, Some(4.0), "centre of x ∈ [0, 8]");
    assert_eq!(s.sheet.center_y_um, Some(3.0));
    sole_issue(
        &with("/sheet/waist_x_um", json!(1.0)),
        "sheet.waist_x_um",
        &["gaussian"],
    );
}

#[test]
fn origin_default_centres_the_block_on_zero() {
    let p = job::prepare(
        &with("/specimen/size_um", json!([10, 20, 30])).to_string(),
        &Limits::default(),
        &DataDir::confined("."),
    )
    .unwrap();
    assert_eq!(p.scene.grid.origin_um, [-5.0, -10.0, -15.0]);
    assert_eq!(p.spec.specimen.origin_um, Some([-5.0, -10.0, -15.0]));
}

// ---- custom dyes and files ----

const EX: [[f64; 2]; 3] = [[400.0, 0.0], [480.0, 2.0], [520.0, 0.0]];
const EM: [[f64; 2]; 3] = [[500.0, 0.0], [530.0, 1.0], [560.0, 0.0]];

fn custom_dye_job(ex: Value, em: Value) -> Value {
    let mut j = minimal_job();
    set(
        &mut j,
        "/dyes",
        json!([{ "name": "my-dye", "extinction_coefficient": 50000, "quantum_yield": 0.5,
                 "excitation": ex, "emission": em }]),
    );
    set(&mut j, "/specimen/objects/0/dye", json!("My-Dye"));
    j
}

fn csv_text(points: &[[f64; 2]]) -> String {
    let mut s = String::from("wavelength_nm,value\n");
    for p in points {
        s.push_str(&format!("{},{}\n", p[0], p[1]));
    }
    s
}

#[test]
fn custom_dye_inline_is_normalised_and_used() {
    let j = custom_dye_job(json!(EX), json!(EM));
    let p =
        job::prepare(&j.to_string(), &Limits::default(), &DataDir::confined(".")).expect("valid");
    assert_eq!(p.scene.dyes.len(), 1);
    let d = &p.scene.dyes[0];
    assert_eq!(d.name, "my-dye");
    // excitation peak-normalised (the 2.0 becomes 1), emission to unit area
    // (docs/physics.md, eqs. (5), (6))
    assert!((d.excitation.max() - 1.0).abs() < 1e-12);
    assert_eq!(d.excitation.peak_nm(), 480.0);
    assert!((d.emission.integral() - 1.0).abs() < 1e-12);
    assert_eq!(d.emission.peak_nm(), 530.0);
    assert_eq!(d.emission.at(600.0), 0.0, "zero outside the points");
    // σ = 3.8235e-13 · ε · ex(λ), and half-way up the linear ramp ex = 0.5
    assert!((d.sigma(480.0) - 3.8235e-13 * 50000.0).abs() < 1e-20);
    assert!((d.sigma(440.0) - 0.5 * 3.8235e-13 * 50000.0).abs() < 1e-20);
    // an inline dye with a bad spectrum is refused with its path
    sole_issue(
        &custom_dye_job(json!([[500, 1.0]]), json!(EM)),
        "dyes[0].excitation",
        &["two", "got 1"],
    );
    sole_issue(
        &custom_dye_job(json!(EX), json!([[500, 0.0], [600, 0.0]])),
        "dyes[0].emission",
        &["zero everywhere"],
    );
}

#[test]
fn custom_dyes_shadow_builtins_and_must_have_distinct_names() {
    // a job may redefine a built-in name: its own definition wins
    let mut j = custom_dye_job(json!(EX), json!(EM));
    set(&mut j, "/dyes/0/name", json!("EGFP"));
    set(&mut j, "/specimen/objects/0/dye", json!("egfp"));
    let p = job::prepare(&j.to_string(), &Limits::default(), &DataDir::confined(".")).unwrap();
    assert_eq!(
        p.scene.dyes[0].epsilon, 50000.0,
        "the job's EGFP, not the built-in"
    );
    assert_eq!(p.scene.dyes[0].emission.peak_nm(), 530.0);
    // two definitions of one name (case-insensitively) are refused
    let mut j = custom_dye_job(json!(EX), json!(EM));
    let mut twin = j["dyes"][0].clone();
    twin["name"] = json!("MY-DYE");
    j["dyes"].as_array_mut().unwrap().push(twin);
    sole_issue(&j, "dyes[1].name", &["twice", "MY-DYE"]);
    sole_issue(
        &with_dye_field("quantum_yield", json!(1.5)),
        "dyes[0].quantum_yield",
        &["(0, 1]", "got 1.5"],
    );
    sole_issue(
        &with_dye_field("extinction_coefficient", json!(0)),
        "dyes[0].extinction_coefficient",
        &["must be > 0", "got 0"],
    );
}

fn with_dye_field(field: &str, v: Value) -> Value {
    let mut j = custom_dye_job(json!(EX), json!(EM));
    j["dyes"][0][field] = v;
    j
}

#[test]
fn malformed_dye_csv_is_refused_with_path_and_line() {
    let dir = scratch("dye-csv-bad");
    std::fs::write(dir.join("ex.csv"), "wavelength_nm,value\n400,0\n480,one\n").unwrap();
    let j = custom_dye_job(json!({ "csv": "ex.csv" }), json!(EM));
    let e = job::prepare(&j.to_string(), &Limits::default(), &DataDir::confined(&dir))
        .expect_err("bad CSV");
    let all = e.issues();
    assert_eq!(all.len(), 1, "{all:?}");
    assert_eq!(all[0].path, "dyes[0].excitation.csv");
    assert!(all[0].message.contains("line 3"), "{all:?}");
}

#[test]
fn custom_dye_from_csv_matches_the_same_points_inline() {
    let dir = scratch("dye-csv");
    std::fs::create_dir_all(dir.join("spectra")).unwrap();
    std::fs::write(dir.join("spectra/ex.csv"), csv_text(&EX)).unwrap();
    std::fs::write(dir.join("spectra/em.csv"), csv_text(&EM)).unwrap();
    let j = custom_dye_job(
        json!({ "csv": "spectra/ex.csv" }),
        json!({ "csv": "spectra/em.csv" }),
    );
    let from_csv = job::prepare(&j.to_string(), &Limits::default(), &DataDir::confined(&dir))
        .expect("csv dye loads");
    let inline = job::prepare(
        &custom_dye_job(json!(EX), json!(EM)).to_string(),
        &Limits::default(),
        &DataDir::confined("."),
    )
    .unwrap();
    assert_eq!(
        from_csv.scene.dyes[0].excitation,
        inline.scene.dyes[0].excitation
    );
    assert_eq!(
        from_csv.scene.dyes[0].emission,
        inline.scene.dyes[0].emission
    );

    // through the CLI, paths resolve against the job file's directory, not the cwd
    let job_path = dir.join("job.json");
    std::fs::write(&job_path, j.to_string()).unwrap();
    let elsewhere = scratch("dye-csv-cwd");
    let o = lsfm(&["check", job_path.to_str().unwrap()], &elsewhere);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // a missing file is an input error naming the field
    std::fs::remove_file(dir.join("spectra/em.csv")).unwrap();
    let o = lsfm(&["check", job_path.to_str().unwrap()], &elsewhere);
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("dyes[0].emission.csv"), "{stderr}");
    assert_no_panic(&stderr);
}

#[test]
fn confined_data_dir_refuses_paths_outside_it() {
    let dir = scratch("confined");
    for bad in ["../x.csv", "/etc/passwd", "spectra/../../x.csv"] {
        let cases = [
            (
                custom_dye_job(json!({ "csv": bad }), json!(EM)),
                "dyes[0].excitation.csv",
            ),
            (
                with("/channels/0/filter", json!({ "csv": bad })),
                "channels[0].filter.csv",
            ),
            (
                with("/camera", json!({ "qe": { "csv": bad } })),
                "camera.qe.csv",
            ),
        ];
        for (j, path) in cases {
            let e = job::prepare(&j.to_string(), &Limits::default(), &DataDir::confined(&dir))
                .expect_err("must be refused");
            assert!(e.is_input_error());
            let all = e.issues();
            assert_eq!(all.len(), 1, "{all:?}");
            assert_eq!(all[0].path, path);
            assert!(all[0].message.contains("inside"), "{all:?}");
            assert!(all[0].message.contains(bad), "names the value: {all:?}");
        }
    }
    // an empty file name is caught by validation already
    sole_issue(
        &with("/channels/0/filter", json!({ "csv": " " })),
        "channels[0].filter.csv",
        &["empty"],
    );
}
