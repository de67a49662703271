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

/// Builds a job's scene (voxelization included) and renders its one section when asked.
fn measure(text: &str, render_section: bool) -> Value {
    let data = DataDir::confined(".");
    let t0 = Instant::now();
    let prepared = match crate::job::prepare(text, &Limits::default(), &data) {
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
    SpecimenBench { cases }
}
