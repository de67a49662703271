//! `stack.ome.zarr`: the rendered z-stack as OME-Zarr 0.5 (Zarr v3, docs/formats.md §4.2;
//! the specimen's `specimen.ome.zarr` of §4.3 is here too),
//! written with the zarrs crate section by section as they finish, so a reader sees the
//! finished sections while the job runs: the image `0`, `1`, … (channels × z × y × x,
//! float32 expected photoelectrons, each level half the last in x and y), and the label
//! image `labels/label/0`, … (uint32, one channel). Chunks of one channel, one section and
//! 256 × 256 pixels, zstd-compressed; a section writes only its own chunks.

use super::ometiff::OmeMeta;
use super::OutputError;
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;
use zarrs::array::codec::ZstdCodec;
use zarrs::array::{data_type, Array, ArrayBuilder};
use zarrs::filesystem::FilesystemStore;
use zarrs::group::GroupBuilder;
use zarrs::storage::ReadableWritableListableStorage;

/// The store's directory name in a job's output.
pub const STACK_ZARR: &str = "stack.ome.zarr";

/// Chunk edge in x and y, pixels.
const CHUNK: u64 = 256;

/// zstd level: fast, and a noisy float image's bytes gain little from more.
const ZSTD_LEVEL: i32 = 3;

type Store = ReadableWritableListableStorage;

/// The open store of one job's stack.
pub struct ZarrStack {
    image: Vec<Array<dyn zarrs::storage::ReadableWritableListableStorageTraits>>,
    labels: Vec<Array<dyn zarrs::storage::ReadableWritableListableStorageTraits>>,
    /// (width, height) of each level.
    sizes: Vec<(u64, u64)>,
    channels: u64,
}

fn err(what: &str, e: impl std::fmt::Display) -> OutputError {
    OutputError::Encode {
        what: format!("{STACK_ZARR}: {what}"),
        message: e.to_string(),
    }
}

/// The pyramid's levels: level 0 the sensor's W × H, each next one ⌈½⌉ of the last in x
/// and y, until both fit in one chunk.
pub fn level_sizes(w: u64, h: u64) -> Vec<(u64, u64)> {
    let mut out = vec![(w, h)];
    while let Some(&(a, b)) = out.last() {
        if a <= CHUNK && b <= CHUNK {
            break;
        }
        out.push((a.div_ceil(2), b.div_ceil(2)));
    }
    out
}

/// The `multiscales` entry of an image (axes c, z, y, x), its `levels` levels scaled from
/// `scale0` (the per-axis size of a level-0 sample) by 2^l in x and y, and in z too where
/// `in_z` (a pyramid of cubes).
fn multiscales(name: &str, levels: usize, scale0: [f64; 4], in_z: bool) -> Value {
    let datasets: Vec<Value> = (0..levels)
        .map(|l| {
            let f = (1u64 << l) as f64;
            let fz = if in_z { f } else { 1.0 };
            json!({
                "path": l.to_string(),
                "coordinateTransformations": [{
                    "type": "scale",
                    "scale": [scale0[0], scale0[1] * fz, scale0[2] * f, scale0[3] * f],
                }],
            })
        })
        .collect();
    json!([{ "name": name, "axes": axes(), "datasets": datasets }])
}

/// The groups of an image with its label image: the root, with `multiscales` for `name`
/// and `omero.channels`, `labels/` naming its one label image, and `labels/label/` with
/// the same multiscales and its `image-label` (`colours`, where known) pointing back.
fn put_groups(
    store: &Store,
    name: &str,
    ms: impl Fn(&str) -> Value,
    omero: Vec<Value>,
    colours: Option<Vec<Value>>,
) -> Result<(), OutputError> {
    put_group(
        store,
        "/",
        json!({ "version": "0.5", "multiscales": ms(name), "omero": { "channels": omero } }),
    )?;
    put_group(
        store,
        "/labels",
        json!({ "version": "0.5", "labels": ["label"] }),
    )?;
    let image_label = match colours {
        Some(c) => json!({ "version": "0.5", "colors": c, "source": { "image": "../../" } }),
        None => json!({ "version": "0.5", "source": { "image": "../../" } }),
    };
    put_group(
        store,
        "/labels/label",
        json!({ "version": "0.5", "multiscales": ms("label"), "image-label": image_label }),
    )
}

/// Distinct label colours for viewers (RGBA), cycling through a fixed palette.
fn label_colour(i: usize) -> [u8; 4] {
    const PALETTE: [[u8; 3]; 8] = [
        [230, 25, 75],
        [60, 180, 75],
        [255, 225, 25],
        [0, 130, 200],
        [245, 130, 48],
        [145, 30, 180],
        [70, 240, 240],
        [240, 50, 230],
    ];
    let [r, g, b] = PALETTE[i % PALETTE.len()];
    [r, g, b, 255]
}

/// An array of this module: `shape` in (c, z, y, x), `chunk` its chunk shape, float32 (0.0
/// fill) or uint32 (0 fill), zstd-compressed, its metadata stored.
fn new_array(
    store: &Store,
    path: &str,
    shape: Vec<u64>,
    chunk: Vec<u64>,
    float: bool,
    store_metadata: bool,
) -> Result<Array<dyn zarrs::storage::ReadableWritableListableStorageTraits>, OutputError> {
    let mut b = if float {
        ArrayBuilder::new(shape, chunk, data_type::float32(), 0.0f32)
    } else {
        ArrayBuilder::new(shape, chunk, data_type::uint32(), 0u32)
    };
    let a = b
        .bytes_to_bytes_codecs(vec![Arc::new(ZstdCodec::new(ZSTD_LEVEL, false))])
        .dimension_names(["c", "z", "y", "x"].into())
        .build(store.clone(), path)
        .map_err(|e| err(path, e))?;
    if store_metadata {
        a.store_metadata().map_err(|e| err(path, e))?;
    }
    Ok(a)
}

/// A group at `path` whose attributes hold `ome`, its metadata stored.
fn put_group(store: &Store, path: &str, ome: Value) -> Result<(), OutputError> {
    let mut g = GroupBuilder::new()
        .build(store.clone(), path)
        .map_err(|e| err(path, e))?;
    g.attributes_mut().insert("ome".into(), ome);
    g.store_metadata().map_err(|e| err(path, e))
}

/// Opens the store at `path`, emptied first (`fresh`) of what an earlier run left.
fn open_store(path: &Path, fresh: bool) -> Result<Store, OutputError> {
    if fresh && path.exists() {
        std::fs::remove_dir_all(path).map_err(|source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    }
    Ok(Arc::new(
        FilesystemStore::new(path).map_err(|e| err("opening the store", e))?,
    ))
}

/// The axes (c, z, y, x) of every image here, space in micrometres.
fn axes() -> Value {
    let space = |n: &str| json!({ "name": n, "type": "space", "unit": "micrometer" });
    json!([{ "name": "c", "type": "channel" }, space("z"), space("y"), space("x")])
}

impl ZarrStack {
    /// Creates (or, `fresh` false, reopens for a resumed job: the chunks of the sections
    /// already written stay) the store in `dir` for a stack described by `meta`, with
    /// `labels` the label ids the specimen holds (for their colours).
    pub fn open(
        dir: &Path,
        meta: &OmeMeta,
        labels: &[u32],
        fresh: bool,
    ) -> Result<Self, OutputError> {
        Self::with_metadata(dir, meta, Some(labels), fresh)
    }

    /// The store in `dir` (kept as it is: the caller's own) for writing sections' chunks
    /// only: no group or array
    /// metadata is written (a worker of the shared queue stages one section's chunks; the
    /// metadata, the same bytes for every section, is the job's, written by
    /// [`open`](Self::open)).
    pub fn chunks_only(dir: &Path, meta: &OmeMeta) -> Result<Self, OutputError> {
        Self::with_metadata(dir, meta, None, false)
    }

    /// [`open`](Self::open) with `labels`, or without any metadata written (`None`).
    fn with_metadata(
        dir: &Path,
        meta: &OmeMeta,
        labels: Option<&[u32]>,
        fresh: bool,
    ) -> Result<Self, OutputError> {
        let store = open_store(&dir.join(STACK_ZARR), fresh)?;
        let [w, h, nz] = meta.size;
        let (w, h, nz) = (w as u64, h as u64, nz as u64);
        let channels = meta.channels.len() as u64;
        let sizes = level_sizes(w, h);
        let [px, py, pz] = meta.physical_um;
        let scale0 = [1.0, pz, py, px];
        let omero: Vec<Value> = meta
            .channels
            .iter()
            .map(|c| json!({ "label": c.name, "active": true }))
            .collect();
        if let Some(labels) = labels {
            let colours: Vec<Value> = labels
                .iter()
                .enumerate()
                .map(|(i, &l)| json!({ "label-value": l, "rgba": label_colour(i) }))
                .collect();
            let ms = |n: &str| multiscales(n, sizes.len(), scale0, false);
            put_groups(&store, &meta.name, ms, omero, Some(colours))?;
        }
        let store_metadata = labels.is_some();
        let array = |prefix: &str, l: usize, c: u64, float: bool| {
            let (w, h) = sizes[l];
            let shape = vec![c, nz, h, w];
            new_array(
                &store,
                &format!("{prefix}{l}"),
                shape,
                vec![1, 1, CHUNK, CHUNK],
                float,
                store_metadata,
            )
        };
        let image = (0..sizes.len())
            .map(|l| array("/", l, channels, true))
            .collect::<Result<Vec<_>, _>>()?;
        let labels = (0..sizes.len())
            .map(|l| array("/labels/label/", l, 1, false))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            image,
            labels,
            sizes,
            channels,
        })
    }

    /// Writes section `z`: `planes[c]` its channel images and `label` its label image, row
    /// major at the sensor's size, into every level (the mean of each 2 × 2 block of the
    /// level below for the image, its top-left label for the labels).
    pub fn write_section(
        &self,
        z: usize,
        planes: &[&[f32]],
        label: &[u32],
    ) -> Result<(), OutputError> {
        let z = z as u64;
        for (c, plane) in planes.iter().enumerate().take(self.channels as usize) {
            let mut img = plane.to_vec();
            for (l, &(w, h)) in self.sizes.iter().enumerate() {
                if l > 0 {
                    img = halve_mean(&img, self.sizes[l - 1]);
                }
                let c = c as u64;
                self.image[l]
                    .store_array_subset(&[c..c + 1, z..z + 1, 0..h, 0..w], &img)
                    .map_err(|e| err("a section's image", e))?;
            }
        }
        let mut lab = label.to_vec();
        for (l, &(w, h)) in self.sizes.iter().enumerate() {
            if l > 0 {
                lab = halve_pick(&lab, self.sizes[l - 1]);
            }
            self.labels[l]
                .store_array_subset(&[0..1, z..z + 1, 0..h, 0..w], &lab)
                .map_err(|e| err("a section's labels", e))?;
        }
        Ok(())
    }
}

/// One plane of a section as [`read_plane`] gives it: a channel's expected photoelectrons
/// or the label ids, row major (rows along −y, as written).
#[derive(Debug, PartialEq)]
pub enum Plane {
    Image(Vec<f32>),
    Labels(Vec<u32>),
}

/// Which plane [`read_plane`] reads: channel `c` of the image, or the label image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlaneLayer {
    Channel(u64),
    Labels,
}

/// Reads section `z`'s `layer` at full resolution (level 0) from the `stack.ome.zarr` in
/// `dir`: `(width, height, plane)`. A chunk not written yet reads as the fill value (0), so
/// callers ask only for finished sections. `Ok(None)` where the store, the channel or the
/// section does not exist.
pub fn read_plane(
    dir: &Path,
    z: u64,
    layer: PlaneLayer,
) -> Result<Option<(u64, u64, Plane)>, OutputError> {
    let root = dir.join(STACK_ZARR);
    let path = match layer {
        PlaneLayer::Channel(_) => "/0",
        PlaneLayer::Labels => "/labels/label/0",
    };
    if !root
        .join(path.trim_start_matches('/'))
        .join("zarr.json")
        .is_file()
    {
        return Ok(None);
    }
    let store = Arc::new(FilesystemStore::new(&root).map_err(|e| err("opening the store", e))?);
    let a = Array::open(store, path).map_err(|e| err(path, e))?;
    let &[nc, nz, h, w] = a.shape() else {
        return Err(err(path, "not a c × z × y × x array"));
    };
    let c = match layer {
        PlaneLayer::Channel(c) => c,
        PlaneLayer::Labels => 0,
    };
    if c >= nc || z >= nz {
        return Ok(None);
    }
    let subset = [c..c + 1, z..z + 1, 0..h, 0..w];
    let plane = match layer {
        PlaneLayer::Channel(_) => Plane::Image(
            a.retrieve_array_subset::<Vec<f32>>(&subset)
                .map_err(|e| err(path, e))?,
        ),
        PlaneLayer::Labels => Plane::Labels(
            a.retrieve_array_subset::<Vec<u32>>(&subset)
                .map_err(|e| err(path, e))?,
        ),
    };
    Ok(Some((w, h, plane)))
}

/// The specimen's store name in `lsfm specimen`'s output.
pub const SPECIMEN_ZARR: &str = "specimen.ome.zarr";

/// Chunk edge of the specimen's arrays, voxels (in z, y and x).
const SPECIMEN_CHUNK: u64 = 64;

/// Writes the voxelized specimen as `specimen.ome.zarr` in `dir` (docs/formats.md §4.3):
/// concentration (µM, float32, one channel per dye, named `<dye> µM`) and labels (uint32)
/// at the voxel size, rows along −y like the OME-TIFFs, and a pyramid of levels each half
/// the last in x, y and z until one fits a chunk. Chunks of 64³ voxels that hold no dye are
/// not written at all (they read as 0), so the store grows with the occupied bricks, not
/// with the block. Returns the chunks written.
pub fn write_specimen(
    dir: &Path,
    name: &str,
    g: &crate::specimen::Grid,
    dyes: &[(String, f64)],
) -> Result<u64, OutputError> {
    let path = dir.join(SPECIMEN_ZARR);
    let written = write_specimen_store(&path, name, g, dyes);
    // a failed write (a full disk, say) leaves no half store behind
    if written.is_err() {
        let _ = std::fs::remove_dir_all(&path);
    }
    written
}

/// [`write_specimen`] into the store at `path`.
fn write_specimen_store(
    path: &Path,
    name: &str,
    g: &crate::specimen::Grid,
    dyes: &[(String, f64)],
) -> Result<u64, OutputError> {
    let store = open_store(path, true)?;
    let [nx, ny, nz] = g.dims;
    let channels = dyes.len().max(1) as u64;
    let v = g.voxel_um;
    // levels: each halves the last in x, y and z (voxels are cubes) until one fits a chunk
    let mut dims = vec![[nx, ny, nz]];
    while let Some(&d) = dims.last() {
        if d.iter().all(|&k| k as u64 <= SPECIMEN_CHUNK) {
            break;
        }
        dims.push(d.map(|k| k.div_ceil(2)));
    }
    let levels = dims.len();
    let names: Vec<Value> = if dyes.is_empty() {
        vec![json!({ "label": "concentration", "active": true })]
    } else {
        dyes.iter()
            .map(|(d, _)| json!({ "label": format!("{d} µM"), "active": true }))
            .collect()
    };
    let ms = |n: &str| multiscales(n, levels, [1.0, v, v, v], true);
    put_groups(&store, name, ms, names, None)?;
    let chunk = vec![1, SPECIMEN_CHUNK, SPECIMEN_CHUNK, SPECIMEN_CHUNK];
    let mut written = 0;
    for (l, &[lx, ly, lz]) in dims.iter().enumerate() {
        let shape = |c: u64| vec![c, lz as u64, ly as u64, lx as u64];
        let conc = new_array(
            &store,
            &format!("/{l}"),
            shape(channels),
            chunk.clone(),
            true,
            true,
        )?;
        let labels = new_array(
            &store,
            &format!("/labels/label/{l}"),
            shape(1),
            chunk.clone(),
            false,
            true,
        )?;
        written += specimen_level(g, l, [lx, ly, lz], channels as usize, &conc, &labels)?;
    }
    Ok(written)
}

type ZArray = Array<dyn zarrs::storage::ReadableWritableListableStorageTraits>;

/// Writes level `l` of the specimen (`dims` its voxels, each a cube of 2^l grid voxels):
/// per chunk of 64³ that any present brick reaches, the mean concentration of each dye
/// over each cube (absent voxels count as 0; at level 0 the voxel's own value) and the
/// first label met in it (bricks in order, then voxels); chunks without dye are not
/// written. Returns the chunks written.
fn specimen_level(
    g: &crate::specimen::Grid,
    l: usize,
    dims: [usize; 3],
    channels: usize,
    conc: &ZArray,
    labels: &ZArray,
) -> Result<u64, OutputError> {
    use crate::specimen::grid::BRICK;
    use rayon::prelude::*;
    let [nx, ny, nz] = g.dims;
    let [lx, ly, lz] = dims;
    let f = 1usize << l;
    let weight = 1.0 / (f * f * f) as f32;
    let n = SPECIMEN_CHUNK as usize;
    let blocks: Vec<(usize, usize, usize)> = (0..lz.div_ceil(n))
        .flat_map(|cz| {
            (0..ly.div_ceil(n)).flat_map(move |cy| (0..lx.div_ceil(n)).map(move |cx| (cz, cy, cx)))
        })
        .collect();
    let counts = blocks
        .par_iter()
        .map(|&(cz, cy, cx)| -> Result<u64, OutputError> {
            // the chunk's cells, in level voxels (rows along −y), and the grid's voxels
            let (z0, z1) = (cz * n, ((cz + 1) * n).min(lz));
            let (r0, r1) = (cy * n, ((cy + 1) * n).min(ly));
            let (x0, x1) = (cx * n, ((cx + 1) * n).min(lx));
            let (gx0, gx1) = (x0 * f, (x1 * f).min(nx));
            let (gz0, gz1) = (z0 * f, (z1 * f).min(nz));
            // grid rows r0·f .. r1·f are voxel rows iy = ny − 1 − row
            let (gr0, gr1) = (r0 * f, (r1 * f).min(ny));
            let (gy0, gy1) = (ny - gr1, ny - gr0);
            let (w, h, d) = (x1 - x0, r1 - r0, z1 - z0);
            let mut c_data: Vec<Vec<f32>> = Vec::new();
            let mut l_data: Vec<u32> = Vec::new();
            let mut used = vec![false; channels];
            for bz in gz0 / BRICK..gz1.div_ceil(BRICK) {
                for by in gy0 / BRICK..gy1.div_ceil(BRICK) {
                    for bx in gx0 / BRICK..gx1.div_ceil(BRICK) {
                        if !g.brick_present(bx, by, bz) {
                            continue;
                        }
                        if l_data.is_empty() {
                            c_data = vec![vec![0.0f32; w * h * d]; channels];
                            l_data = vec![0u32; w * h * d];
                        }
                        let zs = (bz * BRICK).max(gz0)..((bz + 1) * BRICK).min(gz1);
                        for iz in zs {
                            let ys = (by * BRICK).max(gy0)..((by + 1) * BRICK).min(gy1);
                            for iy in ys {
                                let xs = (bx * BRICK).max(gx0)..((bx + 1) * BRICK).min(gx1);
                                for ix in xs {
                                    let (tag, c) = g.raw(ix, iy, iz);
                                    let dye = (tag >> 24) as usize;
                                    if dye == 0 {
                                        continue;
                                    }
                                    let row = ny - 1 - iy;
                                    let k =
                                        ((iz / f - z0) * h + (row / f - r0)) * w + (ix / f - x0);
                                    c_data[dye - 1][k] += c * weight;
                                    used[dye - 1] = true;
                                    if l_data[k] == 0 {
                                        l_data[k] = tag & 0x00ff_ffff;
                                    }
                                }
                            }
                        }
                    }
                }
            }
            let mut count = 0;
            let sub = |c: u64| {
                [
                    c..c + 1,
                    z0 as u64..z1 as u64,
                    r0 as u64..r1 as u64,
                    x0 as u64..x1 as u64,
                ]
            };
            for (c, data) in c_data.iter().enumerate() {
                if used[c] {
                    conc.store_array_subset(&sub(c as u64), data)
                        .map_err(|e| err("the specimen's concentration", e))?;
                    count += 1;
                }
            }
            if used.iter().any(|&u| u) {
                labels
                    .store_array_subset(&sub(0), &l_data)
                    .map_err(|e| err("the specimen's labels", e))?;
                count += 1;
            }
            Ok(count)
        })
        .try_reduce(|| 0, |a, b| Ok(a + b))?;
    Ok(counts)
}

/// The next level of a `(w, h)` image: each pixel the mean of the (up to) 2 × 2 pixels
/// below it.
fn halve_mean(img: &[f32], (w, h): (u64, u64)) -> Vec<f32> {
    let (w, h) = (w as usize, h as usize);
    let (w2, h2) = (w.div_ceil(2), h.div_ceil(2));
    let mut out = vec![0.0f32; w2 * h2];
    for y in 0..h2 {
        for x in 0..w2 {
            let (mut s, mut n) = (0.0f64, 0u32);
            for (yy, xx) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let (sy, sx) = (2 * y + yy, 2 * x + xx);
                if sy < h && sx < w {
                    s += img[sy * w + sx] as f64;
                    n += 1;
                }
            }
            out[y * w2 + x] = (s / n as f64) as f32;
        }
    }
    out
}

/// The next level of a `(w, h)` label image: each pixel the label at the top-left of the
/// 2 × 2 block below it (labels are ids: they are picked, never averaged).
fn halve_pick(img: &[u32], (w, h): (u64, u64)) -> Vec<u32> {
    let (w, h) = (w as usize, h as usize);
    let (w2, h2) = (w.div_ceil(2), h.div_ceil(2));
    let mut out = vec![0u32; w2 * h2];
    for y in 0..h2 {
        for x in 0..w2 {
            out[y * w2 + x] = img[2 * y * w + 2 * x];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_section_reads_back_plane_by_plane() {
        use super::super::ometiff::OmeChannel;
        let dir = std::env::temp_dir().join(format!("lsfm-zarr-plane-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(read_plane(&dir, 0, PlaneLayer::Labels).unwrap(), None);
        let channel = |n: &str| OmeChannel {
            name: n.into(),
            emission_nm: None,
            excitation_nm: None,
        };
        let meta = OmeMeta {
            name: "t".into(),
            size: [3, 2, 2],
            channels: vec![channel("a"), channel("b")],
            physical_um: [1.0, 1.0, 2.0],
        };
        let z = ZarrStack::open(&dir, &meta, &[4], true).unwrap();
        let (a, b) = ([1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0], [0.5f32; 6]);
        z.write_section(1, &[&a, &b], &[0, 4, 4, 0, 0, 4]).unwrap();
        let got = |z, l| read_plane(&dir, z, l).unwrap();
        assert_eq!(
            got(1, PlaneLayer::Channel(0)),
            Some((3, 2, Plane::Image(a.to_vec())))
        );
        assert_eq!(
            got(1, PlaneLayer::Channel(1)),
            Some((3, 2, Plane::Image(b.to_vec())))
        );
        assert_eq!(
            got(1, PlaneLayer::Labels),
            Some((3, 2, Plane::Labels(vec![0, 4, 4, 0, 0, 4])))
        );
        // a section not written yet reads as the fill value; outside the array: none
        assert_eq!(
            got(0, PlaneLayer::Channel(0)),
            Some((3, 2, Plane::Image(vec![0.0; 6])))
        );
        assert_eq!(got(2, PlaneLayer::Channel(0)), None);
        assert_eq!(got(1, PlaneLayer::Channel(2)), None);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_pyramid_halves_until_a_level_fits_one_chunk() {
        assert_eq!(level_sizes(200, 100), vec![(200, 100)]);
        assert_eq!(
            level_sizes(1000, 300),
            vec![(1000, 300), (500, 150), (250, 75)]
        );
        let img = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        // 3 × 2: the last column averages one pixel pair
        assert_eq!(halve_mean(&img, (3, 2)), vec![3.0, 4.5]);
        assert_eq!(halve_pick(&[7, 8, 9, 1, 2, 3], (3, 2)), vec![7, 9]);
    }
}
