//! Section EXRs (docs/formats.md §2): one float32 channel per acquisition channel (expected
//! photoelectrons per pixel), `counts.<channel>` float32 channels when the camera noise
//! model is on, and `label`, a uint32 channel. ZIP-compressed scan lines in increasing
//! order and no map-typed attributes, so the bytes depend only on the pixels.

use super::OutputError;
use crate::render::SectionResult;
use exr::prelude::*;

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
    }
    list.push(AnyChannel::new("label", FlatSamples::U32(r.label.clone())));
    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new(
        (r.width as usize, r.height as usize),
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
            what: format!("section {} EXR", r.index),
            message: e.to_string(),
        })?;
    Ok(buf.into_inner())
}
