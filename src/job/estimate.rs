//! A job's cost, known before its specimen is built: voxels, samples, and the peak memory of
//! its build and render (docs/jobspec.md, "Memory"). `lsfm check` prints it; the build is
//! refused, with it, where the memory it must take exceeds the job's limit.

use crate::files::BuildError;
use crate::machine::format_bytes;
use crate::render::memory::{field_bytes_max, film_bytes, Block};
use crate::scene::Optics;
use crate::spec::JobSpec;
use crate::specimen::{self, footprint::footprint, Grid};
use serde_json::json;

/// Nanoseconds a sample takes on one thread, for the time estimate: `lsfm bench` measures
/// 140–190 ns for the scenes it runs on a 2-core x86-64 machine of 2026 (docs/jobspec.md,
/// "Memory"); dense tissue at high NA takes longer.
pub const NS_PER_SAMPLE: f64 = 170.0;

/// What a job will take.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Voxels of the specimen's block.
    pub voxels: u64,
    /// Samples over the whole stack: pixels × samples per pixel × sections × channels ×
    /// sheets (two with a two-sided sheet).
    pub samples: u64,
    /// The grid's brick table (allocated whatever the specimen holds).
    pub grid_table_bytes: u64,
    /// The grid at least: the table and the bricks some object is sure to occupy.
    pub grid_bytes_at_least: u64,
    /// The grid at most: the table plus the bricks the objects can occupy, twice over (a
    /// growing array is copied: old and new are held at once).
    pub grid_bytes_at_most: u64,
    /// Whether the grid bound comes from the spec alone (objects read from files count as
    /// the whole block until read).
    pub grid_from_spec_alone: bool,
    /// The sheet's field of one channel and section, the largest over the stack.
    pub field_bytes: u64,
    /// One section's film (see [`film_bytes`]).
    pub film_bytes: u64,
    /// The detection PSF's tables and one table build's Bessel factors
    /// ([`Optics::psf_table_bytes`]), and the path that sizes them.
    pub psf_bytes: u64,
    pub psf_path: &'static str,
}

impl Estimate {
    /// The estimate of a validated, default-filled spec and its optics.
    pub fn of(spec: &JobSpec, optics: &Optics) -> Self {
        let sp = &spec.specimen;
        let dims = specimen::grid_dims(sp.size_um, sp.voxel_size_um);
        let block = Block {
            dims,
            voxel_um: sp.voxel_size_um,
            origin_um: specimen::block_origin(sp),
        };
        let sections = spec.stack.positions();
        let fp = footprint(sp);
        let table = Grid::table_bytes(dims);
        // a brick holds a medium index per voxel besides where objects carry media
        let brick = if optics.media.is_empty() {
            Grid::BRICK_BYTES
        } else {
            Grid::BRICK_BYTES_WITH_MEDIA
        };
        let o = &optics.objective;
        let (psf_bytes, psf_path) = optics.psf_table_bytes();
        Self {
            voxels: dims.iter().map(|&d| d as u64).product(),
            samples: o.width as u64
                * o.height as u64
                * spec.sampling.samples_per_pixel as u64
                * sections.len() as u64
                * optics.channels.len() as u64
                * optics.sheet.sides.sheets() as u64,
            grid_table_bytes: table,
            grid_bytes_at_most: table.saturating_add(fp.bricks_at_most.saturating_mul(2 * brick)),
            grid_bytes_at_least: table.saturating_add(fp.bricks_at_least.saturating_mul(brick)),
            grid_from_spec_alone: fp.from_spec_alone,
            // with bleaching, each cell's survival (a slot and a factor, 16 bytes) beside it
            // both sides lit at once hold a field each
            field_bytes: field_bytes_max(&block, &optics.channels, &sections)
                .saturating_mul(if spec.acquisition.bleaching { 2 } else { 1 })
                .saturating_mul(
                    optics.sheet.sides.sheets() as u64 / optics.sheet.sides.exposures() as u64,
                ),
            // the film, and an sCMOS camera's maps beside it
            film_bytes: film_bytes(
                o.width,
                o.height,
                optics.channels.len(),
                optics.sheet.sides.sheets(),
            ) + optics.noise.as_ref().map_or(0, |n| n.sensor.map_bytes()),
            psf_bytes,
            psf_path,
        }
    }

    /// Bytes the job takes whatever its specimen holds: the field, the film and the PSF's
    /// tables.
    fn render_bytes(&self) -> u64 {
        self.field_bytes + self.film_bytes + self.psf_bytes
    }

    /// Bytes the job takes for sure: the grid at least, the field, the film and the PSF's
    /// tables.
    pub fn fixed_bytes(&self) -> u64 {
        self.grid_bytes_at_least + self.render_bytes()
    }

    /// Peak bytes at most.
    pub fn peak_bytes_at_most(&self) -> u64 {
        self.grid_bytes_at_most + self.render_bytes()
    }

    /// What the grid may take within `limit`: the limit less the field, the film and the
    /// PSF's tables.
    pub fn grid_budget(&self, limit: u64) -> u64 {
        limit.saturating_sub(self.render_bytes())
    }

    /// Seconds the render takes on `threads` threads at [`NS_PER_SAMPLE`].
    pub fn seconds(&self, threads: usize) -> f64 {
        self.samples as f64 * NS_PER_SAMPLE * 1e-9 / threads.max(1) as f64
    }

    /// An error where what the job must take whatever its specimen holds exceeds `limit`,
    /// naming the largest part's JSON path and every part's size.
    pub fn check(&self, limit: u64) -> Result<(), BuildError> {
        if self.fixed_bytes() <= limit {
            return Ok(());
        }
        let parts = [
            ("specimen", "the specimen's grid", self.grid_bytes_at_least),
            ("sheet", "the sheet's field", self.field_bytes),
            ("objective.pixels", "the film", self.film_bytes),
            (self.psf_path, "the PSF's tables", self.psf_bytes),
        ];
        let path = parts.iter().max_by_key(|p| p.2).map_or("specimen", |p| p.0);
        let list: Vec<String> = parts
            .iter()
            .map(|(_, what, b)| format!("{what} {}", format_bytes(*b)))
            .collect();
        Err(crate::files::err(
            path,
            format!(
                "the job needs at least {} ({}), more than the {} it may take (lsfm serve's --max-memory; lsfm render: the memory this machine has available)",
                format_bytes(self.fixed_bytes()),
                list.join(", "),
                format_bytes(limit)
            ),
        ))
    }

    /// The estimate as `lsfm check --json` and the service's 422 give it.
    pub fn json(&self, threads: usize) -> serde_json::Value {
        json!({
            "voxels": self.voxels,
            "samples": self.samples,
            "memory_bytes": {
                "peak_at_most": self.peak_bytes_at_most(),
                "grid_at_most": self.grid_bytes_at_most,
                "grid_from_spec_alone": self.grid_from_spec_alone,
                "field": self.field_bytes,
                "film": self.film_bytes,
                "psf_tables": self.psf_bytes,
            },
            "seconds": { "threads": threads, "estimate": self.seconds(threads) },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::DataDir;

    fn job(voxel_um: f64, size_um: f64, pixels: u32) -> (JobSpec, Optics) {
        let doc = json!({
            "version": 1,
            "specimen": { "voxel_size_um": voxel_um, "size_um": [size_um, size_um, size_um],
                "objects": [{ "type": "box", "center_um": [0, 0, 0],
                    "size_um": [size_um, size_um, size_um], "dye": "EGFP", "concentration_uM": 1 }] },
            "sheet": { "profile": "gaussian", "thickness_um": 3 },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5,
                "pixels": [pixels, pixels] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0, 1.0] }, "sampling": { "samples_per_pixel": 4 }
        });
        let spec = crate::spec::load(&doc.to_string(), &crate::spec::Limits::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let o =
            crate::scene::optics(&spec, &DataDir::confined(".")).unwrap_or_else(|e| panic!("{e}"));
        (spec, o)
    }

    #[test]
    fn the_estimate_bounds_what_the_build_allocates() {
        let (spec, o) = job(1.0, 40.0, 32);
        let e = Estimate::of(&spec, &o);
        assert_eq!(e.voxels, 40 * 40 * 40);
        assert_eq!(e.samples, 32 * 32 * 4 * 2);
        let scene = crate::scene::build(&spec, &DataDir::confined("."), u64::MAX)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.grid.allocated_bytes() <= e.grid_bytes_at_most);
        assert!(e.grid_from_spec_alone);
    }

    #[test]
    fn a_film_past_the_limit_is_refused_naming_the_pixels_and_every_part() {
        let (spec, o) = job(1.0, 8.0, 4096);
        let e = Estimate::of(&spec, &o);
        let err = e.check(64 << 20).err().map(|b| (b.path, b.message));
        let (path, msg) = err.unwrap_or_default();
        assert_eq!(path, "objective.pixels");
        assert!(
            msg.contains("the film") && msg.contains("64.00 MiB"),
            "{msg}"
        );
        assert!(e.check(e.fixed_bytes()).is_ok());
    }

    #[test]
    fn a_specimen_past_its_budget_fails_the_build_cleanly_naming_the_object() {
        let (spec, o) = job(0.5, 40.0, 16);
        let e = Estimate::of(&spec, &o);
        // room for the table and a tenth of the box's bricks
        let budget = e.grid_table_bytes + (e.grid_bytes_at_most - e.grid_table_bytes) / 20;
        let err = crate::scene::build(&spec, &DataDir::confined("."), budget)
            .err()
            .map(|b| (b.path, b.message))
            .unwrap_or_default();
        assert_eq!(err.0, "specimen.objects[0]");
        assert!(err.1.contains("--max-memory"), "{}", err.1);
    }

    /// A job with the detection PSF `objective` fields merged in.
    fn psf_job(extra: serde_json::Value, medium_n: f64) -> (JobSpec, Optics) {
        let mut doc = json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [8, 8, 12],
                "medium": { "refractive_index": medium_n },
                "objects": [{ "type": "box", "center_um": [0, 0, 0],
                    "size_um": [4, 4, 4], "dye": "EGFP", "concentration_uM": 1 }] },
            "sheet": { "profile": "gaussian", "thickness_um": 2 },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5,
                "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        });
        if let (Some(o), Some(e)) = (doc["objective"].as_object_mut(), extra.as_object()) {
            o.extend(e.clone());
        }
        let spec = crate::spec::load(&doc.to_string(), &crate::spec::Limits::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let o =
            crate::scene::optics(&spec, &DataDir::confined(".")).unwrap_or_else(|e| panic!("{e}"));
        (spec, o)
    }

    #[test]
    fn the_psf_tables_are_counted_as_built() {
        // the estimate's table bytes are the built tables' own count, exactly, plus the one
        // build's Bessel factors; a geometric job has none
        let (spec, o) = psf_job(json!({}), 1.33);
        assert_eq!(Estimate::of(&spec, &o).psf_bytes, 0);
        for model in ["scalar", "vectorial"] {
            let (spec, o) = psf_job(json!({ "psf": model }), 1.33);
            let e = Estimate::of(&spec, &o);
            let plan = crate::physics::psf::PsfTable::plan(
                o.psf,
                o.objective.sin2_theta_max().sqrt(),
                o.psf_reach,
            );
            let scene = crate::scene::build(&spec, &DataDir::confined("."), u64::MAX)
                .unwrap_or_else(|e| panic!("{e}"));
            let built = scene.psf.as_ref().map_or(0, |t| t.memory_bytes()) as u64;
            assert!(built > 0);
            assert_eq!(e.psf_bytes, built + plan.build_bytes, "{model}");
            assert_eq!(e.psf_path, "objective.psf");
            assert!(e.fixed_bytes() >= e.psf_bytes + e.film_bytes);
        }
        // an aberrated job: every table of its (depth, k) grid
        let (spec, o) = psf_job(
            json!({ "psf": "scalar", "immersion_index": 1.33, "design": {} }),
            1.45,
        );
        let e = Estimate::of(&spec, &o);
        let build_bytes = o.psf_depth.map_or(0, |d| d.plan.build_bytes);
        let scene = crate::scene::build(&spec, &DataDir::confined("."), u64::MAX)
            .unwrap_or_else(|e| panic!("{e}"));
        let built = scene.psf_depth.as_ref().map_or(0, |t| t.memory_bytes()) as u64;
        assert!(built > 0 && build_bytes > 0);
        assert_eq!(e.psf_bytes, built + build_bytes);
        assert_eq!(e.psf_path, "objective.design");
        // 7 MB of tables against 26 kB for the rest: a limit between the rest and the whole
        // is refused, naming the design
        let rest = e.fixed_bytes() - e.psf_bytes;
        assert!(e.psf_bytes > rest);
        let err = e
            .check(rest + e.psf_bytes / 2)
            .err()
            .map(|b| (b.path, b.message));
        let (path, msg) = err.unwrap_or_default();
        assert_eq!(path, "objective.design");
        assert!(msg.contains("the PSF's tables"), "{msg}");
    }
}
