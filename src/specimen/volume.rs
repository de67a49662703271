//! Imported volumes: a multi-page greyscale TIFF (8, 16 or 32-bit integer, or 32/64-bit
//! float; one page per z plane), or raw samples described by a JSON header
//! `{"size": [nx, ny, nz], "dtype": "uint8" | "uint16" | "uint32" | "float32",
//! "byte_order": "little" | "big"}` (x fastest, then y, then z). Each grid voxel takes the
//! sample nearest its centre: concentration = concentration_uM × scale × value where
//! value ≥ threshold (and > 0), else the voxel is left alone; an optional label volume of the
//! same shape gives per-voxel labels.

use super::grid::Grid;
use super::shapes::{self, Fill};
use super::SpecimenError;
use crate::files::{DataDir, ParseError, Place};

/// A volume of samples, x fastest.
#[derive(Clone, Debug, PartialEq)]
pub struct Volume {
    pub dims: [usize; 3],
    pub data: Vec<f32>,
}

/// How a volume maps onto the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Mapping {
    pub voxel_size_um: [f64; 3],
    /// Corner of the first sample; None = centred on 0.
    pub position_um: Option<[f64; 3]>,
    pub scale: f64,
    pub threshold: f64,
    /// Concentration at scale × value = 1, µM.
    pub max_concentration: f64,
}

fn e(path: &str, m: impl Into<String>) -> SpecimenError {
    SpecimenError::new(path, m)
}

/// What a TIFF decoder's error means, in words of our own: its messages can carry values
/// read from the file, which an error must not repeat.
fn tiff_reason(e: &tiff::TiffError) -> &'static str {
    use tiff::TiffError as E;
    match e {
        E::FormatError(_) => "a well-formed TIFF (its structure is malformed)",
        E::UnsupportedError(_) => {
            "a TIFF this reader supports: uncompressed, LZW, Deflate or PackBits greyscale pages of 8/16/32-bit integers or floats"
        }
        E::IoError(_) => "more data: the TIFF ends early",
        E::LimitsExceeded => "a TIFF within the decoder's memory limits",
        _ => "a TIFF that can be decoded",
    }
}

/// Decodes a multi-page greyscale TIFF. Errors name the page (0-based).
pub fn decode_tiff(bytes: &[u8]) -> Result<Volume, ParseError> {
    use tiff::decoder::{Decoder, DecodingResult};
    let page_at = |index: usize| Place::Item {
        what: "page",
        index,
    };
    let mut d = Decoder::new(std::io::Cursor::new(bytes))
        .map_err(|e| ParseError::new(Place::File, tiff_reason(&e)))?;
    let mut dims = [0usize; 3];
    let mut data = Vec::new();
    loop {
        let page = dims[2];
        let bad = |e: tiff::TiffError| ParseError::new(page_at(page), tiff_reason(&e));
        let (w, h) = d.dimensions().map_err(bad)?;
        match d.colortype().map_err(bad)? {
            tiff::ColorType::Gray(_) => {}
            _ => return Err(ParseError::new(page_at(dims[2]), "a greyscale page")),
        }
        if dims[2] == 0 {
            dims[0] = w as usize;
            dims[1] = h as usize;
        } else if (w as usize, h as usize) != (dims[0], dims[1]) {
            return Err(ParseError::new(
                page_at(dims[2]),
                format!("a page of {} × {}, the first page's size", dims[0], dims[1]),
            ));
        }
        let page: Vec<f32> = match d.read_image().map_err(bad)? {
            DecodingResult::U8(v) => v.into_iter().map(f32::from).collect(),
            DecodingResult::U16(v) => v.into_iter().map(f32::from).collect(),
            DecodingResult::U32(v) => v.into_iter().map(|x| x as f32).collect(),
            DecodingResult::I8(v) => v.into_iter().map(f32::from).collect(),
            DecodingResult::I16(v) => v.into_iter().map(f32::from).collect(),
            DecodingResult::I32(v) => v.into_iter().map(|x| x as f32).collect(),
            DecodingResult::F32(v) => v,
            DecodingResult::F64(v) => v.into_iter().map(|x| x as f32).collect(),
            _ => {
                return Err(ParseError::new(
                    page_at(dims[2]),
                    "8/16/32-bit integer or 32/64-bit float samples",
                ))
            }
        };
        data.extend(page);
        dims[2] += 1;
        if !d.more_images() {
            break;
        }
        d.next_image().map_err(bad)?;
    }
    Ok(Volume { dims, data })
}

/// A raw volume's JSON header.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawHeader {
    size: [usize; 3],
    dtype: String,
    #[serde(default = "little")]
    byte_order: String,
}

fn little() -> String {
    "little".into()
}

/// What the header must hold, for its errors.
const HEADER_FORM: &str = "a header {\"size\": [nx, ny, nz], \"dtype\": \"uint8\" | \"uint16\" | \"uint32\" | \"float32\", \"byte_order\": \"little\" | \"big\"} and no other fields";

/// Parses a raw volume's JSON header. serde_json's messages quote the text they stopped at
/// (a field's name, a string's value), so only its line, column and category are kept.
pub fn parse_raw_header(json: &str) -> Result<RawHeader, ParseError> {
    let h: RawHeader = serde_json::from_str(json).map_err(|e| {
        use serde_json::error::Category;
        let expected = match e.classify() {
            Category::Syntax => "valid JSON",
            Category::Eof => "more JSON: the header ends early",
            Category::Data | Category::Io => HEADER_FORM,
        };
        ParseError::new(
            Place::Field {
                line: e.line(),
                field: e.column(),
            },
            expected,
        )
    })?;
    if !matches!(h.byte_order.as_str(), "little" | "big") {
        return Err(ParseError::new(
            Place::File,
            "byte_order \"little\" or \"big\"",
        ));
    }
    if !matches!(h.dtype.as_str(), "uint8" | "uint16" | "uint32" | "float32") {
        return Err(ParseError::new(
            Place::File,
            "dtype \"uint8\", \"uint16\", \"uint32\" or \"float32\"",
        ));
    }
    Ok(h)
}

/// Decodes raw samples described by their (parsed) header.
pub fn decode_raw(h: &RawHeader, bytes: &[u8]) -> Result<Volume, ParseError> {
    let big = h.byte_order == "big";
    let n = h.size.iter().product::<usize>();
    let size = match h.dtype.as_str() {
        "uint8" => 1,
        "uint16" => 2,
        _ => 4,
    };
    if bytes.len() != n * size {
        return Err(ParseError::new(
            Place::File,
            format!(
                "{} bytes for the header's size {:?} of {}, found {}",
                n * size,
                h.size,
                h.dtype,
                bytes.len()
            ),
        ));
    }
    let data = bytes
        .chunks_exact(size)
        .map(|c| {
            let mut a = [0u8; 4];
            a[..size].copy_from_slice(c);
            if big {
                a[..size].reverse();
            }
            match h.dtype.as_str() {
                "uint8" => a[0] as f32,
                "uint16" => u16::from_le_bytes([a[0], a[1]]) as f32,
                "uint32" => u32::from_le_bytes(a) as f32,
                _ => f32::from_le_bytes(a),
            }
        })
        .collect();
    Ok(Volume { dims: h.size, data })
}

/// Reads a volume named by the spec: TIFF by extension (.tif, .tiff), else raw with a header
/// (`header`, default `file` + ".json"). Errors name the file at fault (the volume or its
/// header) as the spec gave it, and the place in it.
pub fn read(
    data: &DataDir,
    json_path: &str,
    file: &str,
    header: Option<&str>,
) -> Result<Volume, SpecimenError> {
    let bytes = data
        .read_bytes(json_path, file)
        .map_err(|b| e(&b.path, b.message))?;
    let lower = file.to_ascii_lowercase();
    let v = if lower.ends_with(".tif") || lower.ends_with(".tiff") {
        decode_tiff(&bytes).map_err(|m| e(json_path, format!("{file}: {m}")))?
    } else {
        let hname = header.map_or_else(|| format!("{file}.json"), str::to_string);
        let text = data
            .read_text(json_path, &hname)
            .map_err(|b| e(&b.path, b.message))?;
        let h = parse_raw_header(&text).map_err(|m| e(json_path, format!("{hname}: {m}")))?;
        decode_raw(&h, &bytes).map_err(|m| e(json_path, format!("{file}: {m}")))?
    };
    if v.data.is_empty() {
        return Err(e(json_path, format!("{file}: the volume is empty")));
    }
    Ok(v)
}

/// The box the volume covers once mapped: [corner, corner + dims × voxel size].
pub fn extent(vol: &Volume, m: &Mapping) -> ([f64; 3], [f64; 3]) {
    let ext = [0, 1, 2].map(|k| vol.dims[k] as f64 * m.voxel_size_um[k]);
    let corner = m.position_um.unwrap_or(ext.map(|x| -x / 2.0));
    (corner, [0, 1, 2].map(|k| corner[k] + ext[k]))
}

/// Writes a volume into the grid (see the module doc). Errors concern the label volume.
pub fn fill(
    g: &mut Grid,
    vol: &Volume,
    labels: Option<&Volume>,
    m: &Mapping,
    fill: Fill,
) -> Result<(), String> {
    if let Some(l) = labels {
        if l.dims != vol.dims {
            return Err(format!(
                "the label volume is {:?}, the volume {:?}",
                l.dims, vol.dims
            ));
        }
    }
    let (corner, far) = extent(vol, m);
    let range = |k: usize| g.index_range(k, corner[k], far[k]);
    let r = [range(0), range(1), range(2)];
    for iz in r[2].0..r[2].1 {
        if g.over_budget() {
            return Ok(()); // the build reports it (Grid::with_budget)
        }
        for iy in r[1].0..r[1].1 {
            for ix in r[0].0..r[0].1 {
                let c = g.voxel_center([ix, iy, iz]);
                let mut s = [0usize; 3];
                let mut inside = true;
                for k in 0..3 {
                    let t = (c[k] - corner[k]) / m.voxel_size_um[k];
                    if !(t >= 0.0 && t < vol.dims[k] as f64) {
                        inside = false;
                        break;
                    }
                    s[k] = t as usize;
                }
                if !inside {
                    continue;
                }
                let idx = (s[2] * vol.dims[1] + s[1]) * vol.dims[0] + s[0];
                let value = vol.data[idx] as f64;
                if !(value >= m.threshold && value > 0.0) {
                    continue;
                }
                let mut f = fill;
                f.concentration = m.max_concentration * m.scale * value;
                if let Some(l) = labels {
                    let id = l.data[idx].round();
                    if id < 0.0 || id > crate::spec::MAX_LABEL as f32 {
                        return Err(format!(
                            "sample {s:?}: expected a label within 0–{}",
                            crate::spec::MAX_LABEL
                        ));
                    }
                    if id > 0.0 {
                        f.label = id as u32;
                    }
                }
                shapes::write(g, [ix, iy, iz], f, 1.0);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_header_sizes_and_byte_orders() {
        let raw = |h: &str, b: &[u8]| {
            parse_raw_header(h)
                .and_then(|h| decode_raw(&h, b))
                .map_err(|e| e.to_string())
        };
        let v = raw(
            r#"{"size": [2, 1, 1], "dtype": "uint16", "byte_order": "big"}"#,
            &[0, 1, 1, 0],
        )
        .unwrap();
        assert_eq!(v.data, vec![1.0, 256.0]);
        let e = raw(r#"{"size": [2, 2, 1], "dtype": "uint8"}"#, &[0, 1]).unwrap_err();
        assert!(e.contains("4 bytes"), "{e}");
        let e = raw(r#"{"size": [1, 1, 1], "dtype": "int7"}"#, &[0]).unwrap_err();
        assert!(!e.contains("int7"), "{e}");
    }

    #[test]
    fn multipage_tiff_reads_back() {
        use tiff::encoder::{colortype, TiffEncoder};
        let mut buf = std::io::Cursor::new(Vec::new());
        {
            let mut enc = TiffEncoder::new(&mut buf).unwrap();
            for z in 0..3u16 {
                let page: Vec<u16> = (0..6).map(|i| i + 10 * z).collect();
                enc.write_image::<colortype::Gray16>(3, 2, &page).unwrap();
            }
        }
        let v = decode_tiff(buf.get_ref()).unwrap();
        assert_eq!(v.dims, [3, 2, 3]);
        assert_eq!(v.data[6 * 2 + 5], 25.0);
    }
}
