//! Specimen benchmarks (`lsfm bench-specimen`): voxelizing a cortex-like block of procedural
//! neurons, the memory of a sparsely labelled 1 mm × 1 mm × 0.3 mm block at 0.5 µm, and the
//! render time of one section of it against a dense 100 µm block.

use crate::files::DataDir;
use crate::render::{self, Control};
use crate::spec::Limits;
use serde_json::{json, Value};
use std::time::Instant;

/// Results, one JSON object per case.
pub struct SpecimenBench {
    pub cases: Vec<(String, Value)>,
}

impl SpecimenBench {
    pub fn json(&self) -> Value {
        let mut m = serde_json::Map::new();
        m.insert("threads".into(), json!(rayon::current_num_threads()));
        for (k, v) in &self.cases {
            m.insert(k.clone(), v.clone());
        }
        Value::Object(m)
    }

    pub fn text(&self) -> String {
        let mut s = format!(
            "specimen benchmarks ({} threads)\n",
            rayon::current_num_threads()
        );
        for (k, v) in &self.cases {
            s += &format!("{k}:\n");
            if let Some(o) = v.as_object() {
                for (a, b) in o {
                    s += &format!("  {a:<28} {b}\n");
                }
            }
        }
        s
    }
}

fn job(size: [f64; 3], objects: Value, pixels: u32, magnification: f64, spp: u32) -> String {
    json!({
        "version": 1, "name": "bench-specimen", "seed": 11,
        "specimen": { "voxel_size_um": 0.5, "size_um": size, "objects": objects },
        "sheet": { "profile": "gaussian", "thickness_um": 4.0 },
        "objective": { "na": 0.5, "magnification": magnification, "pixel_pitch_um": 6.5,
                       "pixels": [pixels, pixels] },
        "channels": [
            { "name": "GFP", "excitation_nm": 488, "power_w": 0.01,
              "filter": { "bandpass_nm": [525, 50] } }
        ],
        "exposure_s": 0.01,
        "stack": { "start_um": 0.0, "step_um": 1.0, "count": 1 },
        "sampling": { "samples_per_pixel": spp },
        "outputs": { "exr": false, "png": false, "spectra": false, "ome_tiff": false }
    })
    .to_string()
}

fn neurons(count: u32, fraction: f64) -> Value {
    json!([{ "type": "procedural_neurons", "count": count, "labelled_fraction": fraction,
             "dyes": ["EGFP", "mCherry"], "concentration_uM": 5.0, "orientation": "upright",
             "label": 1 }])
}

/// A neurite-like closed mesh as OBJ text: a tube of radius 0.6 µm (32 sides) along a
/// wavy 150 µm path, capped at both ends, and a soma sphere of radius 5 µm (32 × 16) at its
/// start; 20 000 triangles, thin structures like a real neuron's mesh.
fn neurite_obj() -> String {
    use std::f64::consts::TAU;
    use std::fmt::Write;
    let mut s = String::new();
    let (sides, rings, r) = (32usize, 300usize, 0.6);
    let path = |t: f64| {
        [
            -75.0 + 150.0 * t,
            8.0 * (TAU * 2.0 * t).sin(),
            4.0 * (TAU * 3.0 * t).cos(),
        ]
    };
    for i in 0..rings {
        let t = i as f64 / (rings - 1) as f64;
        let c = path(t);
        for j in 0..sides {
            // the ring in the y-z plane (the path runs mostly along x)
            let a = TAU * j as f64 / sides as f64;
            let _ = writeln!(
                s,
                "v {} {} {}",
                c[0],
                c[1] + r * a.cos(),
                c[2] + r * a.sin()
            );
        }
    }
    let ring = |i: usize, j: usize| 1 + i * sides + j % sides;
    for i in 0..rings - 1 {
        for j in 0..sides {
            let _ = writeln!(
                s,
                "f {} {} {} {}",
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j + 1),
                ring(i + 1, j)
            );
        }
    }
    // caps: fans about a centre vertex at each end, oriented outward
    let n = rings * sides;
    for (k, i) in [0, rings - 1].into_iter().enumerate() {
        let c = path(i as f64 / (rings - 1) as f64);
        let _ = writeln!(s, "v {} {} {}", c[0], c[1], c[2]);
        let centre = n + 1 + k;
        for j in 0..sides {
            let (a, b) = if k == 0 {
                (ring(i, j + 1), ring(i, j))
            } else {
                (ring(i, j), ring(i, j + 1))
            };
            let _ = writeln!(s, "f {centre} {a} {b}");
        }
    }
    // the soma: a UV sphere, its own closed surface overlapping the tube's start
    let base = n + 2;
    let (nu, nv, rs) = (32usize, 16usize, 5.0);
    let c = path(0.0);
    for v in 1..nv {
        let th = std::f64::consts::PI * v as f64 / nv as f64;
        for u in 0..nu {
            let ph = TAU * u as f64 / nu as f64;
            let _ = writeln!(
                s,
                "v {} {} {}",
                c[0] + rs * th.sin() * ph.cos(),
                c[1] + rs * th.sin() * ph.sin(),
                c[2] + rs * th.cos()
            );
        }
    }
    let _ = writeln!(s, "v {} {} {}", c[0], c[1], c[2] + rs);
    let _ = writeln!(s, "v {} {} {}", c[0], c[1], c[2] - rs);
    let (top, bottom) = (base + (nv - 1) * nu, base + (nv - 1) * nu + 1);
    let at = |v: usize, u: usize| base + (v - 1) * nu + u % nu;
    for u in 0..nu {
        let _ = writeln!(s, "f {top} {} {}", at(1, u), at(1, u + 1));
        let _ = writeln!(s, "f {bottom} {} {}", at(nv - 1, u + 1), at(nv - 1, u));
        for v in 1..nv - 1 {
            let _ = writeln!(
                s,
                "f {} {} {} {}",
                at(v, u),
                at(v + 1, u),
                at(v + 1, u + 1),
                at(v, u + 1)
            );
        }
    }
    s
}

/// Builds a job's scene (voxelization included) and renders its one section when asked.
fn measure(text: &str, render_section: bool) -> Value {
    measure_in(text, render_section, &DataDir::confined("."))
}

/// [`measure`] with the job's files read from `data`.
fn measure_in(text: &str, render_section: bool, data: &DataDir) -> Value {
    let t0 = Instant::now();
    let prepared = match crate::job::prepare(text, &Limits::default(), data) {
        Ok(p) => p,
        Err(e) => return json!({ "error": e.to_string() }),
    };
    let build_s = t0.elapsed().as_secs_f64();
    let g = &prepared.scene.grid;
    let mut occupied = 0u64;
    g.for_each_occupied(|_, _, _, _, _| occupied += 1);
    let voxels = g.dims.iter().map(|&d| d as u64).product::<u64>();
    let mut v = json!({
        "grid_voxels": voxels,
        "occupied_voxels": occupied,
        "occupied_fraction": occupied as f64 / voxels as f64,
        "bricks_present": g.bricks_present(),
        "grid_memory_mib": g.memory_bytes() as f64 / 1048576.0,
        "dense_memory_mib": voxels as f64 * 8.0 / 1048576.0,
        "build_seconds": build_s,
    });
    if render_section {
        let t1 = Instant::now();
        match render::render_section(&prepared.scene, 0, &Control::default()) {
            Ok(r) => {
                v["render_section_seconds"] = json!(t1.elapsed().as_secs_f64());
                v["pixels"] = json!(r.width as u64 * r.height as u64);
                v["samples_per_pixel"] = json!(prepared.scene.samples_per_pixel);
            }
            Err(e) => v["render_error"] = json!(e.to_string()),
        }
    }
    v
}

/// Runs the specimen benchmarks (`quick`: smaller blocks and fewer neurons).
pub fn run(quick: bool) -> SpecimenBench {
    let mut cases = Vec::new();
    let (side, count) = if quick { (100.0, 40) } else { (300.0, 1000) };
    let (pixels, mag) = if quick { (128, 10.0) } else { (512, 4.0) };
    cases.push((
        format!("voxelize_{count}_neurons_{side}um_block_0.5um"),
        measure(&job([side; 3], neurons(count, 1.0), 64, 20.0, 1), false),
    ));
    let big = if quick {
        [300.0, 300.0, 100.0]
    } else {
        [1000.0, 1000.0, 300.0]
    };
    // cortex: about 90 000 neurons per mm³; 1 % of them labelled
    let n_big = (9.0e4 * big.iter().product::<f64>() * 1e-9) as u32;
    cases.push((
        format!(
            "sparse_block_{}x{}x{}um_{}_neurons_1pct_labelled",
            big[0], big[1], big[2], n_big
        ),
        measure(&job(big, neurons(n_big, 0.01), pixels, mag, 4), true),
    ));
    let dense = json!([{ "type": "box", "center_um": [0, 0, 0], "size_um": [100, 100, 100],
                         "dye": "EGFP", "concentration_uM": 1.0 }]);
    cases.push((
        "dense_100um_block_same_camera".into(),
        measure(&job([100.0; 3], dense, pixels, mag, 4), true),
    ));
    let dir = std::env::temp_dir().join(format!("lsfm-bench-mesh-{}", std::process::id()));
    let mesh_case = match std::fs::create_dir_all(&dir)
        .and_then(|_| std::fs::write(dir.join("neurite.obj"), neurite_obj()))
    {
        Ok(()) => {
            let mesh = json!([{ "type": "mesh", "file": "neurite.obj", "dye": "EGFP",
                                "concentration_uM": 1.0 }]);
            measure_in(
                &job([160.0, 40.0, 30.0], mesh, 64, 20.0, 1),
                false,
                &DataDir::confined(&dir),
            )
        }
        Err(e) => json!({ "error": e.to_string() }),
    };
    let _ = std::fs::remove_dir_all(&dir);
    cases.push(("mesh_neurite_20k_triangles_0.5um".into(), mesh_case));
    SpecimenBench { cases }
}
