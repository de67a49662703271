//! Section EXRs (docs/formats.md §2): one float32 channel per acquisition channel (expected
//! photoelectrons per pixel), `counts.<channel>` float32 channels when the camera model
//! gives counts, and `label`, a uint32 channel; and once per job an sCMOS camera's maps.
//! ZIP-compressed scan lines in increasing order and no map-typed attributes, so the bytes
//! depend only on the pixels.

use super::OutputError;
use crate::physics::sensor_maps::PixelMaps;
use crate::render::SectionResult;
use exr::prelude::*;

/// The file an sCMOS camera's per-pixel maps go to, once per job (docs/formats.md §2).
pub const CAMERA_MAPS: &str = "camera-maps.exr";

/// Encodes an sCMOS camera's maps (offset, gain, read noise, dark electrons per exposure)
/// as one float32 layer each.
pub fn camera_maps_exr_bytes(
    (width, height): (u32, u32),
    maps: &PixelMaps,
) -> std::result::Result<Vec<u8>, OutputError> {
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = [
        ("dark_e", &maps.dark_e),
        ("gain_adu_per_e", &maps.gain_adu_per_e),
        ("offset_adu", &maps.offset_adu),
        ("read_noise_e", &maps.read_noise_e),
    ]
    .into_iter()
    .map(|(name, v)| AnyChannel::new(name, FlatSamples::F32(v.clone())))
    .collect();
    encode((width, height), list, CAMERA_MAPS)
}

/// One layer of the given channels, ZIP-compressed scan lines in increasing order.
fn encode(
    (width, height): (u32, u32),
    list: SmallVec<[AnyChannel<FlatSamples>; 4]>,
    what: &str,
) -> std::result::Result<Vec<u8>, OutputError> {
    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::default(),
        encoding,
        AnyChannels::sort(list),
    );
    let image = Image::from_layer(layer);
    let mut buf = std::io::Cursor::new(Vec::new());
    image
        .write()
        .non_parallel()
        .to_buffered(&mut buf)
        .map_err(|e| OutputError::Encode {
            what: what.to_string(),
            message: e.to_string(),
        })?;
    Ok(buf.into_inner())
}

/// Encodes a section as an EXR file in memory.
pub fn section_exr_bytes(r: &SectionResult) -> std::result::Result<Vec<u8>, OutputError> {
    let mut list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    for c in &r.channels {
        list.push(AnyChannel::new(
            c.name.as_str(),
            FlatSamples::F32(c.expected_e.clone()),
        ));
        if let Some(counts) = &c.counts {
            list.push(AnyChannel::new(
                format!("counts.{}", c.name).as_str(),
                FlatSamples::F32(counts.clone()),
            ));
        }
        for side in &c.sides {
            list.push(AnyChannel::new(
                format!("{}.{}", c.name, side.from.layer()).as_str(),
                FlatSamples::F32(side.expected_e.clone()),
            ));
        }
        if let Some(h) = &c.history {
            for (suffix, layer) in [
                ("ballistic", &h.ballistic),
                ("scattered_excitation", &h.scattered_excitation),
                ("scattered_emission", &h.scattered_emission),
            ] {
                list.push(AnyChannel::new(
                    format!("{}.{suffix}", c.name).as_str(),
                    FlatSamples::F32(layer.clone()),
                ));
            }
        }
    }
    list.push(AnyChannel::new("label", FlatSamples::U32(r.label.clone())));
    encode(
        (r.width, r.height),
        list,
        &format!("section {} EXR", r.index),
    )
}
