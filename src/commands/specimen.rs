//! `lsfm specimen`: voxelize a job's specimen without rendering, and write it as OME-TIFF
//! (concentration per dye, float32; labels, uint32) with `specimen.json`, a summary of
//! voxels occupied per label and of the volume of each neuron.

use crate::files::{BuildError, DataDir};
use crate::output::{ometiff, write_atomic, OutputError};
use crate::scene::scene_dyes;
use crate::spec::JobSpec;
use crate::specimen::{build_specimen, Grid, SpecimenReport};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;
use thiserror::Error;

/// Why the specimen could not be exported.
#[derive(Debug, Error)]
pub enum ExportError {
    #[error("{0}")]
    Build(#[from] BuildError),
    #[error("{0}")]
    Output(#[from] OutputError),
    /// The files would not fit on the disk: refused before anything is built or written.
    #[error("the specimen's OME-TIFFs need about {need} and {dir} has {free} free: write them elsewhere (--out) or use larger voxels or a smaller block")]
    NoRoom {
        dir: String,
        need: String,
        free: String,
    },
}

/// Refuses files of `need` bytes where `free` bytes (if known) cannot hold them.
pub fn check_room(dir: &Path, need: u64, free: Option<u64>) -> Result<(), ExportError> {
    use crate::machine::format_bytes;
    match free {
        Some(f) if f < need => Err(ExportError::NoRoom {
            dir: dir.display().to_string(),
            need: format_bytes(need),
            free: format_bytes(f),
        }),
        _ => Ok(()),
    }
}

/// Per label: occupied voxels and molecules (Σ c · V_voxel · 602.214).
pub fn label_table(g: &Grid) -> Vec<Value> {
    let mut t: BTreeMap<u32, (u64, f64)> = BTreeMap::new();
    g.for_each_occupied(|_, _, _, tag, c| {
        let e = t.entry(tag & 0x00ff_ffff).or_default();
        e.0 += 1;
        e.1 += c as f64;
    });
    let v3 = g.voxel_um.powi(3);
    t.into_iter()
        .map(|(label, (n, c))| {
            json!({
                "label": label,
                "voxels": n,
                "occupied_volume_um3": n as f64 * v3,
                "molecules": c * v3 * crate::physics::units::MOLECULES_PER_UM3_PER_UM,
            })
        })
        .collect()
}

/// Builds the specimen of a loaded job and writes its files into `out`; returns the summary.
pub fn export(spec: &JobSpec, data: &DataDir, out: &Path) -> Result<Value, ExportError> {
    let t0 = Instant::now();
    let dyes = scene_dyes(spec, data)?;
    let dims = crate::specimen::grid_dims(spec.specimen.size_um, spec.specimen.voxel_size_um);
    if spec.outputs.ome_tiff {
        check_room(
            out,
            ometiff::specimen_bytes(dims, dyes.len()),
            crate::machine::free_disk_bytes(out),
        )?;
    }
    let dye_index = |name: &str| crate::scene::dye_index(&dyes, name);
    let (g, report): (Grid, SpecimenReport) =
        build_specimen(&spec.specimen, spec.seed, &dye_index, data).map_err(BuildError::from)?;
    let voxelize_s = t0.elapsed().as_secs_f64();
    std::fs::create_dir_all(out).map_err(|source| OutputError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let t1 = Instant::now();
    let names: Vec<(String, f64)> = dyes
        .iter()
        .map(|d| (d.name.clone(), d.emission.peak_nm()))
        .collect();
    let mut files = Vec::new();
    if spec.outputs.ome_tiff {
        ometiff::write_specimen(out, &spec.name, &g, &names)?;
        files.extend([ometiff::SPECIMEN_CONCENTRATION, ometiff::SPECIMEN_LABEL]);
    }
    let zarr_chunks = if spec.outputs.ome_zarr {
        files.push(crate::output::omezarr::SPECIMEN_ZARR);
        Some(crate::output::omezarr::write_specimen(
            out, &spec.name, &g, &names,
        )?)
    } else {
        None
    };
    let write_s = t1.elapsed().as_secs_f64();
    let summary = json!({
        "name": spec.name,
        "voxel_size_um": g.voxel_um,
        "dims": g.dims,
        "origin_um": g.origin_um,
        "dyes": dyes.iter().map(|d| d.name.clone()).collect::<Vec<_>>(),
        "bricks_present": g.bricks_present(),
        "memory_bytes": g.memory_bytes(),
        "voxelize_seconds": voxelize_s,
        "write_seconds": write_s,
        "files": files,
        "zarr_chunks_written": zarr_chunks,
        "image_axes": "columns along +x, rows along -y (row 0 at the largest y), planes along +z from origin_um[2]",
        "labels": label_table(&g),
        "neurons": report.neurons,
        "meshes": report.meshes,
        "warnings": report.warnings,
    });
    let bytes = serde_json::to_vec_pretty(&summary).map_err(|e| OutputError::Encode {
        what: "specimen.json".into(),
        message: e.to_string(),
    })?;
    write_atomic(&out.join("specimen.json"), &bytes)?;
    Ok(summary)
}
