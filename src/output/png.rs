//! 8-bit PNG previews of sections: one channel in grey, several as a colour composite (each
//! channel tinted by its order: green, magenta, cyan, yellow, …), each scaled so its 99.9th
//! percentile is full scale, with a square-root tone curve for visibility. Previews are for
//! looking at; numbers live in the EXR.

use super::OutputError;
use crate::render::SectionResult;

const TINTS: [[f32; 3]; 6] = [
    [0.0, 1.0, 0.0],
    [1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [1.0, 1.0, 0.0],
    [1.0, 0.3, 0.0],
    [0.3, 0.5, 1.0],
];

fn percentile_999(v: &[f32]) -> f32 {
    let mut s: Vec<f32> = v.iter().copied().filter(|x| *x > 0.0).collect();
    if s.is_empty() {
        return 1.0;
    }
    let k = ((s.len() as f64 * 0.999) as usize).min(s.len() - 1);
    let (_, x, _) = s.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    if *x > 0.0 {
        *x
    } else {
        1.0
    }
}

/// Encodes a section's preview as PNG bytes.
pub fn section_png_bytes(r: &SectionResult) -> Result<Vec<u8>, OutputError> {
    let (w, h) = (r.width, r.height);
    let n = (w * h) as usize;
    let mut rgb = vec![0f32; n * 3];
    let grey = r.channels.len() == 1;
    for (c, ch) in r.channels.iter().enumerate() {
        let scale = 1.0 / percentile_999(&ch.expected_e);
        let tint = if grey {
            [1.0; 3]
        } else {
            TINTS[c % TINTS.len()]
        };
        for (i, v) in ch.expected_e.iter().enumerate() {
            let t = (v * scale).clamp(0.0, 1.0).sqrt();
            for k in 0..3 {
                rgb[i * 3 + k] += t * tint[k];
            }
        }
    }
    let bytes: Vec<u8> = rgb
        .iter()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect();
    let img = image::RgbImage::from_raw(w, h, bytes).ok_or_else(|| OutputError::Encode {
        what: "PNG".into(),
        message: "buffer size".into(),
    })?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| OutputError::Encode {
            what: format!("section {} PNG", r.index),
            message: e.to_string(),
        })?;
    Ok(out.into_inner())
}
