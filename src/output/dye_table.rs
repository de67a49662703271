//! The built-in dye table as JSON, for `lsfm dyes --json` and `GET /v1/dyes`.

/// The built-in dyes: name, aliases, peaks, ε, φ, brightness and source of each.
pub fn json() -> serde_json::Value {
    let dyes: Vec<serde_json::Value> = crate::physics::dye::builtin()
        .iter()
        .map(|d| {
            serde_json::json!({
                "name": d.name,
                "aliases": d.aliases,
                "excitation_peak_nm": d.excitation.peak_nm(),
                "emission_peak_nm": d.emission.peak_nm(),
                "extinction_coefficient": d.epsilon,
                "quantum_yield": d.phi,
                "brightness": d.brightness(),
                "source": d.source,
            })
        })
        .collect();
    serde_json::json!({ "dyes": dyes })
}
