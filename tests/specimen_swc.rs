//! The SWC reader on hand-written files (each soma convention, each malformed case, the
//! line number in every error) and on the real reconstructions of LSFM_REFERENCE_DIR.

use crate::common;

use lsfm::specimen::neuron::{self, Compartments, Lattice, Placement};
use lsfm::specimen::swc::{self, Soma, SwcErrorKind};

fn err_line(text: &str) -> (usize, SwcErrorKind) {
    let e = swc::parse(text).expect_err("malformed file must be refused");
    assert!(
        e.to_string().starts_with(&format!("line {}:", e.line)),
        "{e}"
    );
    (e.line, e.kind)
}

#[test]
fn one_point_soma_is_a_sphere_of_its_radius() {
    let m = swc::parse("# one point\n1 1 1 2 3 7.5 -1\n2 3 20 2 3 1 1\n").unwrap();
    assert_eq!(
        m.soma,
        Soma::Sphere {
            center: [1.0, 2.0, 3.0],
            radius: 7.5
        }
    );
}

#[test]
fn three_point_soma_is_a_sphere_at_the_first_point() {
    // NeuroMorpho.Org's standard: points 2 and 3 at ±r along y, same radius
    let m = swc::parse("1 1 0 0 0 6 -1\n2 1 0 6 0 6 1\n3 1 0 -6 0 6 1\n4 3 10 0 0 1 1\n").unwrap();
    assert_eq!(
        m.soma,
        Soma::Sphere {
            center: [0.0; 3],
            radius: 6.0
        }
    );
}

#[test]
fn contour_soma_is_a_sphere_of_the_mean_radius_at_the_centroid() {
    // a closed octagon of radius 5 about (10, 0, 0) in the xy plane
    let mut text = String::new();
    for k in 0..8 {
        let a = k as f64 * std::f64::consts::TAU / 8.0;
        let parent = if k == 0 { -1 } else { k };
        text += &format!(
            "{} 1 {} {} 0 0.1 {}\n",
            k + 1,
            10.0 + 5.0 * a.cos(),
            5.0 * a.sin(),
            parent
        );
    }
    text += "9 3 10 20 0 1 1\n";
    let m = swc::parse(&text).unwrap();
    match m.soma {
        Soma::Sphere { center, radius } => {
            assert!((center[0] - 10.0).abs() < 1e-9 && center[1].abs() < 1e-9);
            assert!((radius - 5.0).abs() < 1e-9, "{radius}");
        }
        s => panic!("expected a sphere, got {s:?}"),
    }
}

#[test]
fn open_chain_of_soma_points_is_a_stack_of_frusta() {
    let m = swc::parse("1 1 0 0 0 2 -1\n2 1 0 3 0 4 1\n3 1 0 6 0 2 2\n").unwrap();
    assert_eq!(m.soma, Soma::Cylinders(vec![0, 1, 2]));
}

#[test]
fn bad_columns_name_the_line() {
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n# c\n2 3 1 0 0 1\n");
    assert_eq!(line, 3);
    assert_eq!(kind, SwcErrorKind::Columns(6));
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n2 3 1 0 0 1 1 9\n");
    assert_eq!((line, kind), (2, SwcErrorKind::Columns(8)));
    let (line, _) = err_line("1 1 0 0 zero 5 -1\n");
    assert_eq!(line, 1);
}

#[test]
fn missing_parent_names_the_line() {
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n2 3 1 0 0 1 1\n3 3 2 0 0 1 7\n");
    assert_eq!(line, 3);
    assert_eq!(kind, SwcErrorKind::MissingParent);
}

#[test]
fn forward_parent_names_the_line() {
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n2 3 1 0 0 1 3\n3 3 2 0 0 1 1\n");
    assert_eq!(line, 2);
    assert_eq!(kind, SwcErrorKind::ForwardParent { parent_line: 3 });
}

#[test]
fn cycles_name_the_line() {
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n2 3 1 0 0 1 3\n3 3 2 0 0 1 2\n");
    assert!(matches!(kind, SwcErrorKind::Cycle { .. }), "{kind:?}");
    assert!(line == 2 || line == 3);
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n2 3 1 0 0 1 2\n");
    assert_eq!(line, 2);
    assert_eq!(
        kind,
        SwcErrorKind::Cycle {
            cycle: "2 → 2".into()
        }
    );
}

#[test]
fn several_roots_name_the_line() {
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n2 3 1 0 0 1 1\n3 3 9 0 0 1 -1\n");
    assert_eq!(line, 3);
    assert_eq!(kind, SwcErrorKind::SeveralRoots { first_line: 1 });
}

#[test]
fn non_positive_radii_name_the_line() {
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n2 3 1 0 0 0 1\n");
    assert_eq!((line, kind), (2, SwcErrorKind::ZeroRadius));
    let (line, kind) = err_line("1 1 0 0 0 5 -1\n2 3 1 0 0 1 1\n3 3 2 0 0 -0.5 2\n");
    assert_eq!((line, kind), (3, SwcErrorKind::NegativeRadius));
    // read as |r| only when asked
    let abs = swc::RadiusRules {
        abs_negative: true,
        zero_as: None,
    };
    assert!(swc::parse_with("1 1 0 0 0 5 -1\n2 3 1 0 0 -0.5 1\n", abs).is_ok());
}

#[test]
fn each_radius_hint_appears_only_where_it_applies() {
    let zero = swc::parse("1 1 0 0 0 5 -1\n2 3 1 0 0 0 1\n")
        .unwrap_err()
        .to_string();
    assert!(
        zero.contains("zero_radii") && !zero.contains("negative_radii"),
        "{zero}"
    );
    let neg = swc::parse("1 1 0 0 0 5 -1\n2 3 1 0 0 -1 1\n")
        .unwrap_err()
        .to_string();
    assert!(
        neg.contains("negative_radii") && !neg.contains("zero_radii"),
        "{neg}"
    );
}

/// A soma as MorphIO writes it: a contour of points with radius 0 (here a hexagon of
/// circumradius 4 about (10, 0, 0), open: the last point is not back at the first).
const MORPHIO_CONTOUR: &str = "1 1 14 0 0 0 -1\n2 1 12 3.4641 0 0 1\n3 1 8 3.4641 0 0 2\n\
4 1 6 0 0 0 3\n5 1 8 -3.4641 0 0 4\n6 1 12 -3.4641 0 0 5\n7 3 20 0 0 1 1\n8 3 30 0 0 0.5 7\n";

#[test]
fn a_morphio_soma_contour_of_zero_radii_is_read_as_its_outline() {
    let m = swc::parse(MORPHIO_CONTOUR).unwrap();
    match m.soma {
        Soma::Sphere { center, radius } => {
            assert!(
                (center[0] - 10.0).abs() < 1e-9 && center[1].abs() < 1e-9,
                "{center:?}"
            );
            // every contour point is 4 from the centroid
            assert!((radius - 4.0).abs() < 1e-4, "{radius}");
        }
        s => panic!("expected the outline's sphere, got {s:?}"),
    }
    assert!(m.zero_radius_lines.is_empty());
    // a stack of soma points with radius 0 is an outline too
    let m = swc::parse("1 1 0 0 0 0 -1\n2 1 0 6 0 0 1\n3 3 0 0 5 1 1\n").unwrap();
    assert!(matches!(m.soma, Soma::Sphere { radius, .. } if (radius - 3.0).abs() < 1e-9));
}

#[test]
fn a_zero_radius_off_the_soma_is_refused_or_read_as_half_a_voxel_when_asked() {
    let text = "1 1 0 0 0 5 -1\n2 3 10 0 0 0 1\n3 3 20 0 0 1 2\n";
    assert_eq!(err_line(text), (2, SwcErrorKind::ZeroRadius));
    let rules = swc::RadiusRules {
        abs_negative: false,
        zero_as: Some(0.25),
    };
    let m = swc::parse_with(text, rules).unwrap();
    assert_eq!(m.points[1].radius, 0.25);
    assert_eq!(m.zero_radius_lines, vec![2]);
    // a one-point soma of radius 0 has no outline: the same rule
    assert_eq!(
        err_line("1 1 0 0 0 0 -1\n2 3 10 0 0 1 1\n"),
        (1, SwcErrorKind::ZeroRadius)
    );
}

fn bounds(prims: &[neuron::Prim]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in prims {
        let (a, b) = p.bounds();
        for k in 0..3 {
            lo[k] = lo[k].min(a[k]);
            hi[k] = hi[k].max(b[k]);
        }
    }
    (lo, hi)
}

fn voxelized_volume(m: &swc::Morphology, voxel: f64) -> f64 {
    let prims = neuron::primitives(m, &Placement::at([0.0; 3]), Compartments::ALL);
    let (lo, hi) = bounds(&prims);
    let origin = lo.map(|x| x - 2.0 * voxel);
    let dims = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / voxel).ceil() as usize + 4);
    let lat = Lattice {
        dims,
        voxel,
        origin,
    };
    neuron::raster_volume(&lat, &neuron::rasterize(&lat, &prims, 1))
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs the reference data set: build with LSFM_REFERENCE_DIR set (.ci/run does)"
)]
fn reference_reconstructions_read_converge_and_match_their_frusta() {
    let dir = common::reference_dir().join("morphologies");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("LSFM_REFERENCE_DIR/morphologies")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "swc"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .swc files in {}", dir.display());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        // C031097B-I4 stores 815 radii with a minus sign: strict reading names the line,
        // the documented option reads |r|
        let m = match swc::parse(&text) {
            Ok(m) => m,
            Err(e) => {
                assert!(
                    matches!(e.kind, SwcErrorKind::NegativeRadius),
                    "{}: {e}",
                    f.display()
                );
                let abs = swc::RadiusRules {
                    abs_negative: true,
                    zero_as: None,
                };
                swc::parse_with(&text, abs).unwrap()
            }
        };
        let frusta = neuron::frusta_volume(&m, 1.0, Compartments::ALL);
        let coarse = voxelized_volume(&m, 0.5);
        let fine = voxelized_volume(&m, 0.25);
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        println!(
            "{name}: {} points, frusta {frusta:.1} µm³, voxelized {coarse:.1} (0.5 µm) / {fine:.1} (0.25 µm) µm³",
            m.points.len()
        );
        assert!((coarse / fine - 1.0).abs() < 0.03, "{name}: not converged");
        assert!(
            (fine / frusta - 1.0).abs() < 0.10,
            "{name}: {fine} vs frusta {frusta}"
        );
    }
}

const JOB_HEAD: &str = r#"{ "version": 1,
  "sheet": { "thickness_um": 3.0 },
  "objective": { "na": 0.5, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
  "channels": [ { "name": "GFP", "excitation_nm": 488, "photons": 1e10 } ],
  "stack": { "start_um": 0.0, "count": 1 },
  "sampling": { "samples_per_pixel": 1 },
  "specimen": { "voxel_size_um": 0.5, "size_um": [40, 40, 40], "objects": "#;

fn prepare(
    dir: &std::path::Path,
    objects: &str,
) -> Result<lsfm::job::Prepared, lsfm::job::JobError> {
    let text = format!("{JOB_HEAD}{objects} }} }}");
    lsfm::job::prepare(
        &text,
        &lsfm::spec::Limits::default(),
        &lsfm::files::DataDir::confined(dir),
    )
}

#[test]
fn a_bad_swc_in_a_job_names_the_object_the_file_and_the_line() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("swc-job");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("ok.swc"),
        "1 1 0 0 0 4 -1\n2 3 10 0 0 1 1\n3 2 -10 0 0 0.5 1\n",
    )
    .unwrap();
    std::fs::write(dir.join("bad.swc"), "1 1 0 0 0 4 -1\n2 3 10 0 0 1 5\n").unwrap();
    let ok = prepare(
        &dir,
        r#"[ { "type": "swc", "file": "ok.swc", "dye": "EGFP",
        "concentration_uM": 1, "rotation_deg": [0, 0, 90], "compartments": ["soma", "basal"] } ]"#,
    )
    .unwrap();
    let g = &ok.scene.grid;
    // the basal dendrite turned by 90° about z points along +y; the axon is left out
    let at = |p| g.voxel_of(p).map(|[x, y, z]| g.get(x, y, z).label);
    assert_eq!(at([0.0, 8.0, 0.0]), Some(1));
    assert_eq!(at([8.0, 0.0, 0.0]), Some(0));
    assert_eq!(at([0.0, -8.0, 0.0]), Some(0));

    let e = prepare(
        &dir,
        r#"[ { "type": "swc", "file": "bad.swc", "dye": "EGFP", "concentration_uM": 1 } ]"#,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("specimen.objects[0].file") && e.contains("bad.swc") && e.contains("line 2"),
        "{e}"
    );
    let e = prepare(
        &dir,
        r#"[ { "type": "swc", "file": "../ok.swc", "dye": "EGFP", "concentration_uM": 1 } ]"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("inside the job's data directory"), "{e}");
}

#[test]
fn neuron_object_fields_are_checked_with_path_range_and_value() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let e = prepare(dir, r#"[ { "type": "swc", "file": "a.swc", "dye": "EGFP", "concentration_uM": 1, "colour": 3 } ]"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("colour"), "unknown fields are named: {e}");
    let e = prepare(
        dir,
        r#"[ { "type": "procedural_neurons", "count": 5, "labelled_fraction": 1.5,
        "dyes": ["EGFP", "NoSuchDye"], "concentration_uM": 1, "arbor_radius_um": -3 } ]"#,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("specimen.objects[0].labelled_fraction: must be within 0–1, got 1.5"),
        "{e}"
    );
    assert!(
        e.contains("specimen.objects[0].dyes[1]: no such dye"),
        "{e}"
    );
    assert!(
        e.contains("specimen.objects[0].arbor_radius_um: must be within 5–2000 µm, got -3"),
        "{e}"
    );
    let e = prepare(
        dir,
        r#"[ { "type": "tissue", "dyes": ["EGFP"], "concentration_uM": 1 } ]"#,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("needs `files`, `directory` or `placement_csv`"),
        "{e}"
    );
}
