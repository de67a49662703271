//! `lsfm bench --scattering`: the `lsfm bench` dense block in a brain-like scattering
//! medium (μ_s′ = 1 /mm, g = 0.9, so μ_s = 0.01 /µm at every wavelength), rendered with the
//! scattering only removing light (the camera pass alone) and with multiple scattering
//! (docs/physics.md §19), in one run: seconds per section, CPU per camera sample, the
//! scattering pass's sheet photons per second and the share of the light that scattered.

use super::bench::{cpu_seconds, dense_block_job, machine_line};
use crate::files::DataDir;
use crate::job;
use crate::render::{render_section, Control};
use crate::spec::Limits;
use serde_json::{json, Value};
use std::time::Instant;

/// μ_s′ of grey matter's order at 500 nm, /µm, and the anisotropy.
const MU_S_REDUCED: f64 = 0.001;
const G: f64 = 0.9;

/// One render of the block: wall and CPU seconds, camera samples, the detected total and
/// its scattered parts.
fn one(doc: &Value) -> Result<Value, String> {
    let p = job::prepare(
        &doc.to_string(),
        &Limits::default(),
        &DataDir::confined("."),
    )
    .map_err(|e| e.to_string())?;
    let cpu0 = cpu_seconds();
    let t0 = Instant::now();
    let r = render_section(&p.scene, 0, &Control::default()).map_err(|e| e.to_string())?;
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - cpu0;
    let c = &r.channels[0];
    let scattered = c.history.as_ref().map_or(0.0, |h| {
        h.scattered_excitation
            .iter()
            .chain(&h.scattered_emission)
            .map(|&v| v as f64)
            .sum::<f64>()
    });
    Ok(json!({
        "seconds_per_section": wall,
        "cpu_seconds": cpu,
        "samples": c.samples,
        "cpu_ns_per_sample": cpu / c.samples as f64 * 1e9,
        "detected_photoelectrons": c.detected_photoelectrons,
        "scattered_fraction": scattered / c.detected_photoelectrons,
        "sheet_photons": c.history.as_ref().map(|h| h.budget.photons),
    }))
}

/// Runs it (`quick`: 256 × 256 px at 8 spp and 50 000 sheet photons; else 1024 × 1024 at
/// 32 and the default 200 000).
pub fn run(quick: bool) -> Value {
    let (pixels, spp, photons) = if quick {
        (256, 8, 50_000)
    } else {
        (1024, 32, 200_000)
    };
    let mut doc = dense_block_job(100.0, pixels, spp, 9000);
    doc["specimen"]["medium"] = json!({
        "scattering_per_um": MU_S_REDUCED / (1.0 - G), "anisotropy": G,
        "multiple_scattering": false
    });
    doc["sampling"]["scattering_photons"] = json!(photons);
    let ballistic = match one(&doc) {
        Ok(v) => v,
        Err(e) => return json!({ "error": e }),
    };
    doc["specimen"]["medium"]["multiple_scattering"] = json!(true);
    let multiple = match one(&doc) {
        Ok(v) => v,
        Err(e) => return json!({ "error": e }),
    };
    let secs = |v: &Value| v["seconds_per_section"].as_f64().unwrap_or(0.0);
    let extra = secs(&multiple) - secs(&ballistic);
    json!({
        "benchmark": "dense-block-section-scattering",
        "mu_s_per_um": MU_S_REDUCED / (1.0 - G),
        "anisotropy": G,
        "pixels": pixels,
        "samples_per_pixel": spp,
        "sheet_photons": photons,
        "threads": rayon::current_num_threads(),
        "extinction_only": ballistic,
        "multiple_scattering": multiple,
        "seconds_ratio": secs(&multiple) / secs(&ballistic),
        "sheet_photons_per_second": if extra > 0.0 { photons as f64 / extra } else { 0.0 },
        "machine": machine_line(),
    })
}

/// The figures as text.
pub fn text(v: &Value) -> String {
    if let Some(e) = v.get("error") {
        return format!("error: {e}\n");
    }
    let f = |a: &str, k: &str| v[a][k].as_f64().unwrap_or(0.0);
    format!(
        "dense block in a scattering medium (μs {:.3} /µm, g {}), {}×{} px × {} spp, {} sheet photons, {} threads\n\
         extinction only:     {:.2} s per section, {:.1} ns CPU per camera sample\n\
         multiple scattering: {:.2} s per section ({:.2}×), {:.1} ns CPU per camera sample, \
         {:.3e} sheet photons/s, {:.1} % of the light scattered\n",
        v["mu_s_per_um"].as_f64().unwrap_or(0.0), v["anisotropy"], v["pixels"], v["pixels"], v["samples_per_pixel"],
        v["sheet_photons"], v["threads"],
        f("extinction_only", "seconds_per_section"), f("extinction_only", "cpu_ns_per_sample"),
        f("multiple_scattering", "seconds_per_section"), v["seconds_ratio"].as_f64().unwrap_or(0.0),
        f("multiple_scattering", "cpu_ns_per_sample"),
        v["sheet_photons_per_second"].as_f64().unwrap_or(0.0),
        100.0 * f("multiple_scattering", "scattered_fraction"),
    )
}
