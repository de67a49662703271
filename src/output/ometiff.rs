//! OME-TIFF stacks that Fiji (Bio-Formats) and napari open at the right scale
//! (docs/formats.md §4): one IFD per plane in XYZCT order (z fastest, then channel), the
//! OME-XML as raw UTF-8 bytes in the first IFD's ImageDescription (so `µm` stays `µm`),
//! `<TiffData IFD="0" PlaneCount="C·Z"/>` without a UUID, physical sizes in µm, one file
//! per pixel type, BigTIFF when the pixel data would pass 2³² − 2²⁵ bytes (uncompressed:
//! the strips are Deflate-compressed, so the file is smaller).
//!
//! Writers: [`write_specimen`] (the annotated grid: concentration per dye, float32, and the
//! labels, uint32) and [`write_stack`] (a rendered z-stack: expected photoelectrons per
//! channel, float32).

use super::OutputError;
use crate::specimen::Grid;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;
use tiff::encoder::colortype::{ColorType, Gray32, Gray32Float};
use tiff::encoder::{
    Compression, DeflateLevel, TiffEncoder, TiffKind, TiffKindBig, TiffKindStandard, TiffValue,
};
use tiff::tags::{Tag, Type};

/// A channel's name and wavelengths, nm.
#[derive(Clone, Debug, PartialEq)]
pub struct OmeChannel {
    pub name: String,
    pub emission_nm: Option<f64>,
    pub excitation_nm: Option<f64>,
}

/// What the OME-XML says about a stack.
#[derive(Clone, Debug, PartialEq)]
pub struct OmeMeta {
    pub name: String,
    pub size: [u32; 3],
    pub channels: Vec<OmeChannel>,
    /// Physical size of a pixel along x, y and of a z step, µm.
    pub physical_um: [f64; 3],
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// The OME-XML document of a stack with pixel `type_name` (float, uint16, uint32).
pub fn ome_xml(m: &OmeMeta, type_name: &str) -> String {
    let [sx, sy, sz] = m.size;
    let [px, py, pz] = m.physical_um;
    let c = m.channels.len();
    let mut channels = String::new();
    for (i, ch) in m.channels.iter().enumerate() {
        channels += &format!(
            r#"<Channel ID="Channel:0:{i}" Name="{}" SamplesPerPixel="1""#,
            xml_escape(&ch.name)
        );
        if let Some(e) = ch.emission_nm {
            channels += &format!(r#" EmissionWavelength="{e}" EmissionWavelengthUnit="nm""#);
        }
        if let Some(e) = ch.excitation_nm {
            channels += &format!(r#" ExcitationWavelength="{e}" ExcitationWavelengthUnit="nm""#);
        }
        channels += "/>";
    }
    format!(
        concat!(
            r#"<?xml version="1.0" encoding="UTF-8"?>"#,
            r#"<OME xmlns="http://www.openmicroscopy.org/Schemas/OME/2016-06" "#,
            r#"xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" "#,
            r#"xsi:schemaLocation="http://www.openmicroscopy.org/Schemas/OME/2016-06 http://www.openmicroscopy.org/Schemas/OME/2016-06/ome.xsd" "#,
            r#"Creator="lsfm {ver}">"#,
            r#"<Image ID="Image:0" Name="{name}">"#,
            r#"<Pixels ID="Pixels:0" DimensionOrder="XYZCT" Type="{ty}" "#,
            r#"SizeX="{sx}" SizeY="{sy}" SizeZ="{sz}" SizeC="{c}" SizeT="1" "#,
            r#"PhysicalSizeX="{px}" PhysicalSizeXUnit="µm" "#,
            r#"PhysicalSizeY="{py}" PhysicalSizeYUnit="µm" "#,
            r#"PhysicalSizeZ="{pz}" PhysicalSizeZUnit="µm">"#,
            "{channels}",
            r#"<TiffData IFD="0" PlaneCount="{n}"/>"#,
            "</Pixels></Image></OME>"
        ),
        ver = env!("CARGO_PKG_VERSION"),
        name = xml_escape(&m.name),
        ty = type_name,
        sx = sx,
        sy = sy,
        sz = sz,
        c = c,
        px = px,
        py = py,
        pz = pz,
        channels = channels,
        n = c as u64 * sz as u64,
    )
}

/// Whether pixel data of this many bytes needs BigTIFF (tifffile's rule).
pub fn needs_bigtiff(data_bytes: u64) -> bool {
    data_bytes > (1u64 << 32) - (1u64 << 25)
}

/// Every strip is Deflate-compressed (TIFF compression 8, which Bio-Formats, tifffile and
/// napari read), at zlib's fastest level: a sparse specimen's empty planes shrink to almost
/// nothing, at the throughput of a level-1 encoder (docs/formats.md §4).
const COMPRESSION: Compression = Compression::Deflate(DeflateLevel::Fast);

fn encode_err(what: &str, e: impl std::fmt::Display) -> OutputError {
    OutputError::Encode {
        what: what.to_string(),
        message: e.to_string(),
    }
}

fn write_planes<W, K, C>(
    enc: &mut TiffEncoder<W, K>,
    m: &OmeMeta,
    xml: &str,
    plane: &mut dyn FnMut(usize, usize) -> Vec<C::Inner>,
    what: &str,
) -> Result<(), OutputError>
where
    W: Write + Seek,
    K: TiffKind,
    C: ColorType,
    [C::Inner]: TiffValue,
{
    let [w, h, nz] = m.size;
    for c in 0..m.channels.len() {
        for z in 0..nz as usize {
            let data = plane(c, z);
            let mut img = enc.new_image::<C>(w, h).map_err(|e| encode_err(what, e))?;
            if c == 0 && z == 0 {
                let mut bytes = xml.as_bytes().to_vec();
                bytes.push(0);
                let entry = img
                    .encoder()
                    .write_entry_bytes(Type::ASCII, &bytes)
                    .map_err(|e| encode_err(what, e))?;
                let mut dir = tiff::Directory::empty();
                dir.extend([(Tag::ImageDescription, entry)]);
                img.encoder().extend_from(&dir);
            }
            img.write_data(&data).map_err(|e| encode_err(what, e))?;
        }
    }
    Ok(())
}

/// Writes one OME-TIFF of pixel type `C` to `path` (through a temporary name, renamed when
/// complete). `plane(c, z)` gives plane (c, z), row-major, `size[0] × size[1]` samples.
fn write_file<C>(
    path: &Path,
    m: &OmeMeta,
    type_name: &str,
    mut plane: impl FnMut(usize, usize) -> Vec<C::Inner>,
) -> Result<(), OutputError>
where
    C: ColorType,
    [C::Inner]: TiffValue,
{
    let what = path.display().to_string();
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let tmp = path.with_extension("tif.tmp");
    let written = (|| {
        let file = std::fs::File::create(&tmp).map_err(io)?;
        let mut out = BufWriter::new(file);
        let xml = ome_xml(m, type_name);
        let bytes = m.size.iter().map(|&x| x as u64).product::<u64>()
            * m.channels.len() as u64
            * std::mem::size_of::<C::Inner>() as u64;
        if needs_bigtiff(bytes) {
            let mut enc = TiffEncoder::<_, TiffKindBig>::new_big(&mut out)
                .map_err(|e| encode_err(&what, e))?
                .with_compression(COMPRESSION);
            write_planes::<_, _, C>(&mut enc, m, &xml, &mut plane, &what)?;
        } else {
            let mut enc = TiffEncoder::<_, TiffKindStandard>::new(&mut out)
                .map_err(|e| encode_err(&what, e))?
                .with_compression(COMPRESSION);
            write_planes::<_, _, C>(&mut enc, m, &xml, &mut plane, &what)?;
        }
        let file = out.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        drop(file);
        std::fs::rename(&tmp, path).map_err(io)
    })();
    // a failed write (a full disk, say) leaves neither half a file nor the space it took
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Writes a float32 stack.
pub fn write_f32(
    path: &Path,
    m: &OmeMeta,
    plane: impl FnMut(usize, usize) -> Vec<f32>,
) -> Result<(), OutputError> {
    write_file::<Gray32Float>(path, m, "float", plane)
}

/// Writes a uint32 stack.
pub fn write_u32(
    path: &Path,
    m: &OmeMeta,
    plane: impl FnMut(usize, usize) -> Vec<u32>,
) -> Result<(), OutputError> {
    write_file::<Gray32>(path, m, "uint32", plane)
}

/// File names of the specimen's OME-TIFFs.
pub const SPECIMEN_CONCENTRATION: &str = "specimen-concentration.ome.tif";
pub const SPECIMEN_LABEL: &str = "specimen-label.ome.tif";
/// File name of a job's z-stack.
pub const STACK: &str = "stack.ome.tif";

/// Bytes the two specimen OME-TIFFs of a grid of `dims` with `dyes` dyes take at most: the
/// float32 planes of every dye channel (one when there is none), the uint32 label planes, and
/// per plane and file 1 KiB for its directory and tags, plus 64 KiB of OME-XML.
pub fn specimen_bytes(dims: [usize; 3], dyes: usize) -> u64 {
    let voxels = dims.iter().map(|&d| d as u64).product::<u64>();
    let planes = dims[2] as u64;
    let channels = dyes.max(1) as u64;
    voxels * 4 * channels + voxels * 4 + (channels + 1) * planes * 1024 + 2 * 65536
}

/// Writes the annotated grid as two OME-TIFFs in `dir`: concentration (µM) with one channel
/// per dye (named by the dye, at its emission peak), and the label ids. Image rows run along
/// −y (row 0 at the largest y) and columns along +x, like the rendered sections.
pub fn write_specimen(
    dir: &Path,
    name: &str,
    g: &Grid,
    dyes: &[(String, f64)],
) -> Result<(), OutputError> {
    let [nx, ny, nz] = g.dims;
    let size = [nx as u32, ny as u32, nz as u32];
    let v = g.voxel_um;
    let meta = |channels| OmeMeta {
        name: name.to_string(),
        size,
        channels,
        physical_um: [v, v, v],
    };
    let conc_channels = if dyes.is_empty() {
        vec![OmeChannel {
            name: "concentration".into(),
            emission_nm: None,
            excitation_nm: None,
        }]
    } else {
        dyes.iter()
            .map(|(n, em)| OmeChannel {
                name: format!("{n} µM"),
                emission_nm: Some(*em),
                excitation_nm: None,
            })
            .collect()
    };
    write_f32(
        &dir.join(SPECIMEN_CONCENTRATION),
        &meta(conc_channels),
        |c, z| {
            let mut out = vec![0f32; nx * ny];
            for row in 0..ny {
                let iy = ny - 1 - row;
                for ix in 0..nx {
                    let (tag, conc) = g.raw(ix, iy, z);
                    if (tag >> 24) as usize == c + 1 {
                        out[row * nx + ix] = conc;
                    }
                }
            }
            out
        },
    )?;
    let label_channel = vec![OmeChannel {
        name: "label".into(),
        emission_nm: None,
        excitation_nm: None,
    }];
    write_u32(&dir.join(SPECIMEN_LABEL), &meta(label_channel), |_, z| {
        let mut out = vec![0u32; nx * ny];
        for row in 0..ny {
            let iy = ny - 1 - row;
            for ix in 0..nx {
                out[row * nx + ix] = g.raw(ix, iy, z).0 & 0x00ff_ffff;
            }
        }
        out
    })
}

/// Writes a rendered z-stack: `plane(c, z)` is channel c of section z, expected
/// photoelectrons per pixel, `size[0] × size[1]`.
pub fn write_stack(
    path: &Path,
    m: &OmeMeta,
    plane: impl FnMut(usize, usize) -> Vec<f32>,
) -> Result<(), OutputError> {
    write_f32(path, m, plane)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A write that fails part-way (here a plane of the wrong size, which the encoder
    /// refuses) leaves neither the file nor its temporary file behind.
    #[test]
    fn a_failed_write_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("lsfm-ometiff-fail-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.ome.tif");
        let m = OmeMeta {
            name: "x".into(),
            size: [4, 4, 2],
            channels: vec![OmeChannel {
                name: "c".into(),
                emission_nm: None,
                excitation_nm: None,
            }],
            physical_um: [1.0; 3],
        };
        let r = write_f32(&path, &m, |_, z| vec![0.0; if z == 0 { 16 } else { 3 }]);
        assert!(r.is_err());
        assert!(!path.exists());
        assert!(!path.with_extension("tif.tmp").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
