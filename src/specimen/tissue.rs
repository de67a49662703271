//! Blocks of many neurons: where each goes (random placement from the seed or a placement
//! CSV), which ones are labelled and with which dye, and their voxelization in parallel.
//!
//! Neurons are rasterized a chunk at a time in parallel, each into its own sparse list of
//! (voxel, coverage), and the lists are merged into the grid in placement order with the
//! overlap rule of [`super::shapes`]. The merge order is fixed, so the grid does not depend
//! on the number of threads; memory beyond the grid is bounded by one chunk's lists.

use super::crop::{self, Crop};
use super::grid::Grid;
use super::neuron::{self, Compartments, Lattice, Placement, Prim};
use super::shapes::{self, Fill};
use super::swc::Morphology;
use crate::files::{ParseError, Place};
use crate::rng::hash_uniforms;
use crate::spec::Orientation;
use rayon::prelude::*;

/// One neuron of a population, ready to voxelize.
#[derive(Clone, Debug)]
pub struct Placed {
    /// Index into the population's morphologies.
    pub morphology: usize,
    pub placement: Placement,
    pub label: u32,
    /// Index into the object's dye list; None = unlabelled (not voxelized).
    pub dye: Option<usize>,
}

/// What one voxelized neuron became.
#[derive(Clone, Debug, serde::Serialize)]
pub struct NeuronRecord {
    pub label: u32,
    pub dye: String,
    pub source: String,
    pub position_um: [f64; 3],
    /// Sum of the frusta (and soma) volumes from the morphology, whole neuron, µm³.
    pub frusta_volume_um3: f64,
    /// Covered volume inside the block before overlaps with other objects, µm³.
    pub voxelized_volume_um3: f64,
    /// Where the neuron's bounding box lies against the block: "inside", "partly" (cropped
    /// at the faces) or "outside".
    pub crop: Crop,
}

/// Rotation of a placed neuron from three uniforms.
pub fn orient(o: Orientation, u: [f64; 3]) -> [[f64; 3]; 3] {
    match o {
        Orientation::Random => neuron::random_rotation(u),
        Orientation::Upright => neuron::rotation_from_deg([0.0, u[0] * 360.0, 0.0]),
    }
}

/// Random placement of `count` neurons in `region` ([min, max] corners): soma uniform in the
/// region, rotation per `orientation`, labelled with probability `labelled_fraction`, dye
/// drawn uniformly from `n_dyes`. Neuron k uses morphology k mod `n_morph`.
#[allow(clippy::too_many_arguments)]
pub fn random_placement(
    count: usize,
    n_morph: usize,
    region: [[f64; 3]; 2],
    orientation: Orientation,
    scale: f64,
    labelled_fraction: f64,
    n_dyes: usize,
    first_label: u32,
    seed: u64,
) -> Vec<Placed> {
    (0..count)
        .map(|k| {
            let u = hash_uniforms::<8>(&[0x0071_550e, seed, k as u64]);
            let [lo, hi] = region;
            let position = [0, 1, 2].map(|a| lo[a] + u[a] * (hi[a] - lo[a]));
            let labelled = u[6] < labelled_fraction;
            Placed {
                morphology: k % n_morph.max(1),
                placement: Placement {
                    position,
                    rotation: orient(orientation, [u[3], u[4], u[5]]),
                    scale,
                },
                label: first_label + k as u32,
                dye: labelled.then(|| ((u[7] * n_dyes as f64) as usize).min(n_dyes - 1)),
            }
        })
        .collect()
}

/// One row of a placement CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvRow {
    pub file: String,
    pub position: [f64; 3],
    pub rotation_deg: f64,
}

/// Parses `file,x,y,z[,rotation_deg]` rows (rotation about y, degrees; a header row and `#`
/// comments are skipped). Errors name the line and field, never the text.
pub fn parse_placement_csv(text: &str) -> Result<Vec<CsvRow>, ParseError> {
    let mut rows = Vec::new();
    let mut seen_data = false;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        let nums: Vec<Option<f64>> = cols
            .iter()
            .skip(1)
            .map(|c| c.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect();
        if !seen_data && nums.first().is_some_and(|x| x.is_none()) {
            seen_data = true; // a header
            continue;
        }
        seen_data = true;
        if !(cols.len() == 4 || cols.len() == 5) {
            return Err(ParseError::new(
                Place::Line(i + 1),
                format!(
                    "4 or 5 fields (file,x,y,z[,rotation_deg]), found {}",
                    cols.len()
                ),
            ));
        }
        if cols[0].is_empty() {
            return Err(ParseError::new(
                Place::Field {
                    line: i + 1,
                    field: 1,
                },
                "a file name",
            ));
        }
        if let Some(k) = nums.iter().position(Option::is_none) {
            return Err(ParseError::new(
                Place::Field {
                    line: i + 1,
                    field: k + 2,
                },
                "a finite number",
            ));
        }
        let v: Vec<f64> = nums.into_iter().flatten().collect();
        rows.push(CsvRow {
            file: cols[0].to_string(),
            position: [v[0], v[1], v[2]],
            rotation_deg: v.get(3).copied().unwrap_or(0.0),
        });
    }
    Ok(rows)
}

/// Neurons rasterized in parallel per chunk.
const CHUNK: usize = 64;

/// Voxelizes the labelled neurons of a population into `g`, in placement order.
/// `dyes[i]` is (scene dye index, name) for the object's i-th dye; `sources[m]` names
/// morphology m in the records.
#[allow(clippy::too_many_arguments)]
pub fn fill_population(
    g: &mut Grid,
    morphs: &[Morphology],
    sources: &[String],
    placed: &[Placed],
    dyes: &[(u8, String)],
    concentration: f64,
    comps: Compartments,
    salt: u64,
) -> Vec<NeuronRecord> {
    let lat = Lattice::of(g);
    let block = [g.origin_um, g.max_um()];
    let labelled: Vec<&Placed> = placed.iter().filter(|p| p.dye.is_some()).collect();
    let frusta: Vec<f64> = morphs
        .iter()
        .map(|m| neuron::frusta_volume(m, 1.0, comps))
        .collect();
    let mut records = Vec::with_capacity(labelled.len());
    let raster_chunk = |chunk: &[&Placed]| -> Vec<(Vec<(u64, f32)>, Crop)> {
        chunk
            .par_iter()
            .map(|p| {
                let prims: Vec<Prim> =
                    neuron::primitives(&morphs[p.morphology], &p.placement, comps);
                let (lo, hi) = neuron::prims_bounds(&prims);
                (
                    neuron::rasterize(&lat, &prims, salt ^ p.label as u64),
                    crop::classify(lo, hi, block),
                )
            })
            .collect()
    };
    let chunks: Vec<&[&Placed]> = labelled.chunks(CHUNK).collect();
    let mut pending = chunks.first().map(|c| raster_chunk(c));
    for (ci, chunk) in chunks.iter().enumerate() {
        let Some(rasters) = pending.take() else { break };
        // merge this chunk (in order) while the next one is rasterized
        let next = chunks.get(ci + 1);
        let (_, next_rasters) = rayon::join(
            || merge_chunk(g, &lat, chunk, &rasters, dyes, concentration),
            || next.map(|c| raster_chunk(c)),
        );
        pending = next_rasters;
        for (p, (r, crop)) in chunk.iter().zip(&rasters) {
            let (_, name) = &dyes[p.dye.unwrap_or(0)];
            records.push(NeuronRecord {
                label: p.label,
                dye: name.clone(),
                source: sources[p.morphology].clone(),
                position_um: p.placement.position,
                frusta_volume_um3: frusta[p.morphology] * p.placement.scale.powi(3),
                voxelized_volume_um3: neuron::raster_volume(&lat, r),
                crop: *crop,
            });
        }
    }
    records
}

/// Writes one chunk's rasters into the grid, in placement order.
fn merge_chunk(
    g: &mut Grid,
    lat: &Lattice,
    chunk: &[&Placed],
    rasters: &[(Vec<(u64, f32)>, Crop)],
    dyes: &[(u8, String)],
    concentration: f64,
) {
    for (p, (r, _)) in chunk.iter().zip(rasters) {
        let fill = Fill {
            dye: dyes[p.dye.unwrap_or(0)].0,
            concentration,
            label: p.label,
            medium: 0,
        };
        for &(k, cov) in r {
            shapes::write(g, lat.unkey(k), fill, cov as f64);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placement_csv_with_header_and_errors_with_lines() {
        let rows =
            parse_placement_csv("file,x,y,z,rotation\na.swc, 1, 2, 3, 90\n# c\nb.swc,0,0,0\n")
                .unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].rotation_deg, 90.0);
        assert_eq!(rows[1].position, [0.0; 3]);
        let e = parse_placement_csv("a.swc,1,2\n").unwrap_err().to_string();
        assert!(e.starts_with("line 1:"), "{e}");
        let e = parse_placement_csv("a.swc,1,2,3\nb.swc,1,x,3\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("line 2, field 3:"), "{e}");
    }

    #[test]
    fn sparse_labelling_follows_the_fraction() {
        let p = random_placement(
            2000,
            3,
            [[0.0; 3], [100.0; 3]],
            Orientation::Random,
            1.0,
            0.1,
            2,
            1,
            9,
        );
        let n = p.iter().filter(|x| x.dye.is_some()).count();
        // binomial(2000, 0.1): sd ≈ 13.4
        assert!((150..250).contains(&n), "{n}");
        assert!(p.iter().any(|x| x.dye == Some(1)));
        assert_eq!(p[5].label, 6);
    }
}
