//! `lsfm bench --noise`: how long a clean image takes. On the `lsfm bench` dense block and
//! on scenes/cortex-block.json (its middle section, its scattering as extinction only: the
//! camera pass alone), a reference is rendered at 16× the
//! largest samples per pixel (sobol, the mean of two renders with other seeds, whose
//! difference measures the reference's own noise); then for each sampler and samples per
//! pixel, and for sobol with adaptive sampling at a list of targets (capped at the
//! reference's count), the relative RMS error per pixel against the reference (over the
//! reference's pixels above 1 % of its maximum, the reference's own noise removed in
//! quadrature), the CPU seconds, and the CPU seconds to 1 % relative RMS error derived from
//! them (see [`to_one_percent`]).

use super::bench::{cpu_seconds, dense_block_job, machine};
use crate::files::DataDir;
use crate::job;
use crate::render::{render_section, Control};
use crate::scene::Scene;
use crate::spec::{Limits, SamplerSpec};
use serde_json::{json, Value};
use std::time::Instant;

/// The error the derived figure is for.
const TARGET_ERROR: f64 = 0.01;

/// The cortex block of scenes/, as shipped.
const CORTEX: &str = include_str!("../../scenes/cortex-block.json");

/// Reference samples per pixel: this times the largest measured.
const REFERENCE_FACTOR: u32 = 16;

/// One configuration's measurement.
#[derive(Clone, Debug)]
struct Run {
    sampler: &'static str,
    spp: u32,
    target: Option<f64>,
    samples: u64,
    error: f64,
    estimated: Option<f64>,
    cpu: f64,
    wall: f64,
}

impl Run {
    fn json(&self) -> Value {
        json!({
            "sampler": self.sampler, "samples_per_pixel": self.spp,
            "target_relative_noise": self.target, "samples": self.samples,
            "relative_rms_error": self.error, "estimated_relative_noise": self.estimated,
            "cpu_seconds": self.cpu, "wall_seconds": self.wall,
            "cpu_ns_per_sample": if self.samples > 0 { self.cpu / self.samples as f64 * 1e9 } else { 0.0 },
        })
    }
}

/// A section's images, one per channel, as f64.
type Images = Vec<Vec<f64>>;

fn render(scene: &Scene, section: usize) -> Result<(Images, u64, Option<f64>, f64, f64), String> {
    let cpu0 = cpu_seconds();
    let t0 = Instant::now();
    let r = render_section(scene, section, &Control::default()).map_err(|e| e.to_string())?;
    let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - cpu0);
    let images = r
        .channels
        .iter()
        .map(|c| c.expected_e.iter().map(|&v| v as f64).collect())
        .collect();
    let samples = r.channels.iter().map(|c| c.samples).sum();
    // the worst channel's estimate
    let est = r
        .channels
        .iter()
        .filter_map(|c| c.estimated_relative_noise)
        .fold(None, |a: Option<f64>, e| Some(a.map_or(e, |a| a.max(e))));
    Ok((images, samples, est, cpu, wall))
}

/// Relative RMS error per pixel of `x` against `reference`: √(mean of ((x − r)/r)²) over
/// the pixels of every channel whose reference is above 1 % of that channel's maximum.
pub fn relative_rms_error(x: &Images, reference: &Images) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (xc, rc) in x.iter().zip(reference) {
        let max = rc.iter().copied().fold(0.0, f64::max);
        for (&a, &r) in xc.iter().zip(rc) {
            if r > 0.01 * max && r > 0.0 {
                s += ((a - r) / r).powi(2);
                n += 1;
            }
        }
    }
    if n == 0 {
        f64::NAN
    } else {
        (s / n as f64).sqrt()
    }
}

/// Least-squares line y = a + b x.
fn fit(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 0.0).then(|| (my - sxy / sxx * mx, sxy / sxx))
}

/// CPU seconds to [`TARGET_ERROR`] for one sampler's runs at fixed samples per pixel: the
/// error's law err = A · spp^(−α) fitted in log–log over the runs with spp ≥ 4 (the
/// asymptotic regime; all runs if fewer than two), solved for err = 1 %, and the CPU
/// seconds there from the line cpu = c₀ + c₁ spp fitted over all runs (c₀: the
/// excitation field and the set-up). For adaptive runs (a list of targets) the law
/// err = B · cpu^(−β) is fitted log–log over them and solved for 1 % the same way.
fn to_one_percent(runs: &[&Run]) -> Value {
    let adaptive = runs.iter().any(|r| r.target.is_some());
    let ok: Vec<&&Run> = runs
        .iter()
        .filter(|r| r.error.is_finite() && r.error > 0.0)
        .collect();
    if adaptive {
        let pts: Vec<(f64, f64)> = ok
            .iter()
            .filter(|r| r.cpu > 0.0)
            .map(|r| (r.cpu.ln(), r.error.ln()))
            .collect();
        return match fit(&pts) {
            Some((a, b)) if b < 0.0 => {
                let beta = -b;
                json!({ "method": "err = B cpu^-beta fitted log-log over the targets",
                        "beta": beta, "cpu_seconds": ((a - TARGET_ERROR.ln()) / beta).exp() })
            }
            _ => json!({ "method": "no decreasing error to fit", "cpu_seconds": null }),
        };
    }
    let asym: Vec<(f64, f64)> = ok
        .iter()
        .filter(|r| r.spp >= 4)
        .map(|r| ((r.spp as f64).ln(), r.error.ln()))
        .collect();
    let pts = if asym.len() >= 2 {
        asym
    } else {
        ok.iter()
            .map(|r| ((r.spp as f64).ln(), r.error.ln()))
            .collect()
    };
    let cost: Vec<(f64, f64)> = ok.iter().map(|r| (r.spp as f64, r.cpu)).collect();
    match (fit(&pts), fit(&cost)) {
        (Some((a, b)), Some((c0, c1))) if b < 0.0 => {
            let alpha = -b;
            let spp = ((a - TARGET_ERROR.ln()) / alpha).exp();
            // runs shorter than the CPU clock's tick (or a busy machine) can make the cost
            // look flat or falling in spp: then no time is derived, rather than a wrong one
            let cpu = (c1 > 0.0).then(|| c0.max(0.0) + c1 * spp);
            json!({ "method": "err = A spp^-alpha fitted log-log over spp >= 4; cpu = c0 + c1 spp",
                    "alpha": alpha, "samples_per_pixel": spp,
                    "cpu_seconds": cpu, "cpu_seconds_per_spp": c1, "cpu_seconds_fixed": c0 })
        }
        _ => json!({ "method": "no decreasing error to fit", "cpu_seconds": null }),
    }
}

/// One scene's measurements.
fn measure(
    name: &str,
    mut scene: Scene,
    section: usize,
    spps: &[u32],
    targets: &[f64],
) -> Result<Value, String> {
    let max_spp = spps.iter().copied().max().unwrap_or(1);
    let seed = scene.seed;
    // the reference: sobol at 16× the largest spp, two other seeds (independent of the
    // runs and of each other); their mean is the reference, and half their squared
    // difference estimates its own squared error, removed from every run's
    let ref_spp = max_spp * REFERENCE_FACTOR;
    scene.sampler = SamplerSpec::Sobol;
    scene.target_relative_noise = None;
    scene.samples_per_pixel = ref_spp;
    scene.seed = seed.wrapping_add(0x5eed);
    let (ref_a, samples_a, ref_est, cpu_a, _) = render(&scene, section)?;
    scene.seed = seed.wrapping_add(0x5eee);
    let (ref_b, samples_b, _, cpu_b, _) = render(&scene, section)?;
    let reference: Images = ref_a
        .iter()
        .zip(&ref_b)
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect())
        .collect();
    // rel. error of one reference render ≈ relative_rms_error(a, b)/√2; of their mean,
    // half that
    let ref_error = relative_rms_error(&ref_a, &ref_b) / 2.0;
    let corrected = |e: f64| (e * e - ref_error * ref_error).max(0.0).sqrt();
    let (ref_samples, ref_cpu) = (samples_a + samples_b, cpu_a + cpu_b);
    scene.seed = seed;
    let mut runs = Vec::new();
    for (label, sampler) in [
        ("independent", SamplerSpec::Independent),
        ("sobol", SamplerSpec::Sobol),
    ] {
        for &spp in spps {
            scene.sampler = sampler;
            scene.samples_per_pixel = spp;
            let (img, samples, estimated, cpu, wall) = render(&scene, section)?;
            runs.push(Run {
                sampler: label,
                spp,
                target: None,
                samples,
                error: corrected(relative_rms_error(&img, &reference)),
                estimated,
                cpu,
                wall,
            });
        }
    }
    // adaptive: sobol, capped at the reference's count
    for &t in targets {
        scene.sampler = SamplerSpec::Sobol;
        scene.samples_per_pixel = ref_spp;
        scene.target_relative_noise = Some(t);
        let (img, samples, estimated, cpu, wall) = render(&scene, section)?;
        runs.push(Run {
            sampler: "sobol+adaptive",
            spp: ref_spp,
            target: Some(t),
            samples,
            error: corrected(relative_rms_error(&img, &reference)),
            estimated,
            cpu,
            wall,
        });
    }
    let of = |label: &str| -> Vec<&Run> { runs.iter().filter(|r| r.sampler == label).collect() };
    let derived: Vec<(&str, Value)> = ["independent", "sobol", "sobol+adaptive"]
        .into_iter()
        .map(|l| (l, to_one_percent(&of(l))))
        .collect();
    let base = derived[0].1["cpu_seconds"].as_f64();
    let ratio = |v: &Value| match (base, v["cpu_seconds"].as_f64()) {
        (Some(b), Some(x)) if x > 0.0 => json!(b / x),
        _ => Value::Null,
    };
    let cpu_per_sample = |label: &str| {
        let rs = of(label);
        let (c, n) = rs
            .iter()
            .fold((0.0, 0u64), |(c, n), r| (c + r.cpu, n + r.samples));
        if n > 0 {
            c / n as f64 * 1e9
        } else {
            0.0
        }
    };
    Ok(json!({
        "scene": name,
        "section": section,
        "pixels": [scene.objective.width, scene.objective.height],
        "channels": scene.channels.len(),
        "reference": { "sampler": "sobol", "samples_per_pixel": ref_spp, "renders": 2,
                       "seeds": [seed.wrapping_add(0x5eed), seed.wrapping_add(0x5eee)],
                       "samples": ref_samples, "cpu_seconds": ref_cpu,
                       "relative_rms_error": ref_error, "estimated_relative_noise_of_one": ref_est },
        "runs": runs.iter().map(Run::json).collect::<Vec<_>>(),
        "to_1_percent": derived.iter().map(|(l, v)| {
            let mut v = v.clone();
            v["sampler"] = json!(l);
            v["speedup_vs_independent"] = ratio(&v);
            v
        }).collect::<Vec<_>>(),
        "cpu_ns_per_sample": { "independent": cpu_per_sample("independent"), "sobol": cpu_per_sample("sobol") },
    }))
}

/// Runs the noise benchmark (full: 1–32 spp, targets 0.2, 0.1, 0.05, references at 512
/// spp). `quick`: 96² pixels of the dense block and 64² of the cortex block at 1–8 spp
/// (references at 128 spp), for a test.
pub fn run(quick: bool) -> Value {
    let (spps, targets, px_block, px_cortex): (&[u32], &[f64], u32, u32) = if quick {
        (&[1, 2, 4, 8], &[0.4, 0.2, 0.1], 96, 64)
    } else {
        (&[1, 2, 4, 8, 16, 32], &[0.2, 0.1, 0.05], 1024, 300)
    };
    let limits = Limits::default();
    let data = DataDir::confined(".");
    let mut scenes = Vec::new();
    let t0 = Instant::now();
    // the lsfm bench block (its magnification keeps the field of view at the block's size)
    let block = dense_block_job(100.0, px_block, 1, 9000);
    let mut cortex: Value = match serde_json::from_str(CORTEX) {
        Ok(v) => v,
        Err(e) => return json!({ "error": e.to_string() }),
    };
    if quick {
        cortex["objective"]["pixels"] = json!([px_cortex, px_cortex]);
    }
    // the camera samplers' error against samples per pixel: the scattered light's pass
    // (docs/physics.md §19) has its own photon count and noise, so it is left out here
    cortex["specimen"]["medium"]["multiple_scattering"] = json!(false);
    for (name, doc, section) in [
        ("bench-dense-block", block, 0usize),
        ("cortex-block", cortex, 2),
    ] {
        let p = match job::prepare(&doc.to_string(), &limits, &data) {
            Ok(p) => p,
            Err(e) => return json!({ "error": format!("{name}: {e}") }),
        };
        match measure(name, p.scene, section, spps, targets) {
            Ok(v) => scenes.push(v),
            Err(e) => return json!({ "error": format!("{name}: {e}") }),
        }
    }
    json!({
        "benchmark": "noise",
        "target_error": TARGET_ERROR,
        "error_metric": "relative RMS error per pixel against the reference, over the reference's pixels above 1 % of its maximum (per channel)",
        "machine": machine(),
        "quick": quick,
        "seconds": t0.elapsed().as_secs_f64(),
        "scenes": scenes,
    })
}

/// The figures as text: per scene, the CPU seconds to 1 % and the ratios.
pub fn text(v: &Value) -> String {
    let mut out = String::new();
    if let Some(e) = v.get("error") {
        return format!("error: {e}\n");
    }
    for s in v["scenes"].as_array().into_iter().flatten() {
        out += &format!(
            "{} ({} px):\n",
            s["scene"].as_str().unwrap_or(""),
            s["pixels"]
        );
        for r in s["runs"].as_array().into_iter().flatten() {
            out += &format!(
                "  {:<15} spp {:>4} target {:>6}  error {:.4}  cpu {:.2} s\n",
                r["sampler"].as_str().unwrap_or(""),
                r["samples_per_pixel"],
                r["target_relative_noise"],
                r["relative_rms_error"].as_f64().unwrap_or(f64::NAN),
                r["cpu_seconds"].as_f64().unwrap_or(f64::NAN),
            );
        }
        for d in s["to_1_percent"].as_array().into_iter().flatten() {
            out += &format!(
                "  to 1 %: {:<15} {:.2} CPU s ({}× independent)\n",
                d["sampler"].as_str().unwrap_or(""),
                d["cpu_seconds"].as_f64().unwrap_or(f64::NAN),
                d["speedup_vs_independent"],
            );
        }
    }
    out
}
