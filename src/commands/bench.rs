//! `lsfm bench`: the renderer on the reference benchmark problem — a 100 µm block at 0.5 µm
//! voxels densely filled with labelled objects, a 5 µm sheet, 1024 × 1024 pixels at 32
//! samples per pixel — with machine-readable figures (samples per second, seconds per
//! section, CPU time per camera sample, voxels visited per sample, peak memory).

use crate::files::DataDir;
use crate::job::{self, Prepared};
use crate::physics::psf::PsfTable;
use crate::physics::psf_depth::DepthPsf;
use crate::render::{render_section, Control};
use crate::rng::hash_uniforms;
use crate::spec::Limits;
use serde_json::{json, Value};
use std::time::Instant;

/// CPU seconds per camera sample of the founding paper's published code (Abdellah et al.
/// 2015, see docs/physics.md; the lower bound of its 70–700 µs range): the baseline the
/// project's goal of a 1000× speed-up is measured against.
pub const PAPER_CPU_SECONDS_PER_SAMPLE: f64 = 70e-6;

/// Results of a benchmark run.
#[derive(Clone, Debug)]
pub struct Bench {
    pub figures: Value,
}

impl Bench {
    pub fn json(&self) -> Value {
        self.figures.clone()
    }

    pub fn text(&self) -> String {
        let f = &self.figures;
        format!(
            "dense block {} µm at {} µm voxels ({} objects, {:.0} % of voxels filled), {}×{} px × {} spp, {} threads\n\
             build {:.2} s; section {:.2} s wall, {:.3e} samples/s, {:.1} ns CPU per sample ({:.0}× fewer than 70 µs), \
             {:.1} voxels visited per sample, peak memory {:.0} MiB\n",
            f["block_um"], f["voxel_um"], f["objects"], f["filled_fraction"].as_f64().unwrap_or(0.0) * 100.0,
            f["pixels"], f["pixels"], f["samples_per_pixel"], f["threads"],
            f["build_seconds"].as_f64().unwrap_or(0.0),
            f["seconds_per_section"].as_f64().unwrap_or(0.0),
            f["samples_per_second"].as_f64().unwrap_or(0.0),
            f["cpu_ns_per_sample"].as_f64().unwrap_or(0.0),
            f["speedup_vs_paper_cpu_per_sample"].as_f64().unwrap_or(0.0),
            f["voxels_visited_per_sample"].as_f64().unwrap_or(0.0),
            f["peak_memory_bytes"].as_f64().unwrap_or(0.0) / (1024.0 * 1024.0),
        )
    }
}

/// Process CPU time (user + system), seconds, from /proc/self/stat (clock ticks of 1/100 s).
pub fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // fields after the parenthesised command name; utime and stime are fields 14 and 15
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// The machine in a few words: its logical CPUs.
pub fn machine_line() -> String {
    format!(
        "{} logical CPUs",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    )
}

/// The machine as the benchmarks report it: [`machine_line`], the CPU's model name
/// (/proc/cpuinfo), the threads rendering and the build of the tile loop picked.
pub fn machine() -> Value {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_default();
    json!({
        "description": machine_line(),
        "cpu_model": model,
        "arch": std::env::consts::ARCH,
        "threads": rayon::current_num_threads(),
        "renderer_build": crate::render::film::tile_build(),
    })
}

/// Peak resident memory of the process, bytes (VmHWM).
pub fn peak_memory_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<u64>().ok())
            })
        })
        .map_or(0, |kb| kb * 1024)
}

/// The dense reference block: random spheres (radius 1–4 µm, one label each, EGFP at
/// 0.5–5 µM) until about `target_fill` of the block is covered, plus a bead field.
pub fn dense_block_job(block_um: f64, pixels: u32, spp: u32, objects: usize) -> Value {
    let half = block_um / 2.0;
    let mut objs: Vec<Value> = (0..objects)
        .map(|i| {
            let u = hash_uniforms::<5>(&[0xbe4c, i as u64]);
            json!({ "type": "sphere",
                    "center_um": [-half + u[0] * block_um, -half + u[1] * block_um, -half + u[2] * block_um],
                    "radius_um": 1.0 + 3.0 * u[3], "dye": "EGFP", "concentration_uM": 0.5 + 4.5 * u[4],
                    "label": i + 1 })
        })
        .collect();
    objs.push(json!({ "type": "beads", "count": 2000, "radius_um": 0.1, "dye": "EGFP", "concentration_uM": 50.0,
                      "seed": 11, "label": objects + 1 }));
    json!({
        "version": 1, "name": "bench-dense-block", "seed": 1,
        "specimen": { "voxel_size_um": 0.5, "size_um": [block_um, block_um, block_um], "objects": objs },
        "sheet": { "profile": "uniform", "thickness_um": 5.0 },
        "objective": { "na": 0.5, "magnification": 6.5 * pixels as f64 / block_um, "pixel_pitch_um": 6.5,
                       "pixels": [pixels, pixels] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "power_w": 0.01, "filter": { "bandpass_nm": [525, 50] } }],
        "exposure_s": 0.01,
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": spp }
    })
}

/// Runs the benchmark (`quick`: 256 × 256 px at 8 spp) with `sampler` (a
/// `sampling.sampler` name) and the detection PSF `psf` (an `objective.psf` name).
/// With `design` (and a diffraction PSF) the objective has a design and the medium index
/// 1.45: the aberrated PSF of docs/physics.md §21.
pub fn run(quick: bool, sampler: &str, psf: &str, design: bool) -> Bench {
    let (pixels, spp) = if quick { (256, 8) } else { (1024, 32) };
    let block = 100.0;
    let objects = 9000;
    let t0 = Instant::now();
    let mut doc = dense_block_job(block, pixels, spp, objects);
    doc["sampling"]["sampler"] = json!(sampler);
    doc["objective"]["psf"] = json!(psf);
    if design && psf != "geometric" {
        doc["objective"]["design"] = json!({});
        doc["specimen"]["medium"] = json!({ "refractive_index": 1.45 });
    }
    let p: Prepared = match job::prepare(
        &doc.to_string(),
        &Limits::default(),
        &DataDir::confined("."),
    ) {
        Ok(p) => p,
        Err(e) => {
            return Bench {
                figures: json!({ "error": e.to_string() }),
            }
        }
    };
    let build_s = t0.elapsed().as_secs_f64();
    // the PSF table again, timed on its own (the build above made the scene's): one per
    // job, however many channels
    let psf_table = p
        .scene
        .psf
        .as_ref()
        .map(|t| {
            let t1 = Instant::now();
            let again = PsfTable::build(t.model, t.sin_alpha, t.b_max());
            (t1.elapsed().as_secs_f64(), again.memory_bytes())
        })
        .or(p.scene.psf_depth.as_ref().map(|t| {
            let t1 = Instant::now();
            let again = DepthPsf::build(t.model, t.mismatch, t.plan, t.surface_z, t.toward);
            (t1.elapsed().as_secs_f64(), again.memory_bytes())
        }));
    let g = &p.scene.grid;
    let mut filled = 0usize;
    g.for_each_occupied(|_, _, _, _, _| filled += 1);
    let total_voxels = g.dims.iter().product::<usize>();
    let ctl = Control::default();
    let cpu0 = cpu_seconds();
    let t1 = Instant::now();
    let r = match render_section(&p.scene, 0, &ctl) {
        Ok(r) => r,
        Err(e) => {
            return Bench {
                figures: json!({ "error": e.to_string() }),
            }
        }
    };
    let wall = t1.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - cpu0;
    let c = &r.channels[0];
    let samples = c.samples as f64;
    let cpu_per_sample = cpu / samples;
    Bench {
        figures: json!({
            "benchmark": "dense-block-section",
            "block_um": block,
            "voxel_um": g.voxel_um,
            "objects": objects + 1,
            "voxels": total_voxels,
            "filled_fraction": filled as f64 / total_voxels as f64,
            "grid_memory_bytes": g.memory_bytes(),
            "sheet_thickness_um": 5.0,
            "pixels": pixels,
            "samples_per_pixel": spp,
            "sampler": sampler,
            "psf": psf,
            "design": design && psf != "geometric",
            "psf_table_seconds": psf_table.map(|t| t.0),
            "psf_table_bytes": psf_table.map(|t| t.1),
            "threads": rayon::current_num_threads(),
            "build_seconds": build_s,
            "seconds_per_section": wall,
            "samples": c.samples,
            "samples_per_second": samples / wall,
            "cpu_seconds": cpu,
            "cpu_ns_per_sample": cpu_per_sample * 1e9,
            "speedup_vs_paper_cpu_per_sample": PAPER_CPU_SECONDS_PER_SAMPLE / cpu_per_sample,
            "voxels_visited_per_sample": c.voxels_visited as f64 / samples,
            "detected_photoelectrons": c.detected_photoelectrons,
            "peak_memory_bytes": peak_memory_bytes(),
            "machine": machine_line(),
            "renderer_build": crate::render::film::tile_build(),
        }),
    }
}
