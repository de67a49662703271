//! The Stanford PLY reader: ASCII, binary little- and big-endian.

use super::{parse_err, MeshError, TriMesh};
use crate::files::Place;

#[derive(Clone, Copy, Debug, PartialEq)]
enum PlyType {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl PlyType {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
    fn read(self, b: &[u8], big: bool) -> f64 {
        macro_rules! rd {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                if big {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        match self {
            Self::I8 => b[0] as i8 as f64,
            Self::U8 => b[0] as f64,
            Self::I16 => rd!(i16, 2),
            Self::U16 => rd!(u16, 2),
            Self::I32 => rd!(i32, 4),
            Self::U32 => rd!(u32, 4),
            Self::F32 => rd!(f32, 4),
            Self::F64 => rd!(f64, 8),
        }
    }
}

struct PlyProp {
    name: String,
    ty: PlyType,
    /// Count type of a list property.
    list: Option<PlyType>,
}

struct PlyElement {
    name: String,
    count: usize,
    props: Vec<PlyProp>,
}

/// The body's values, read one at a time: whitespace-separated tokens of an ASCII body (each
/// with its line and field), or binary samples (with their byte offset).
struct Body<'a> {
    tokens: Option<Box<dyn Iterator<Item = (usize, usize, &'a str)> + 'a>>,
    bytes: &'a [u8],
    /// Offset of the body in the file, for byte positions.
    start: usize,
    pos: usize,
    big: bool,
    /// Where the last value was read.
    last: Place,
}

impl Body<'_> {
    fn next(&mut self, ty: PlyType) -> Result<f64, MeshError> {
        if let Some(tk) = self.tokens.as_mut() {
            let (line, field, s) = tk
                .next()
                .ok_or_else(|| parse_err(Place::File, "more values: the PLY body ends early"))?;
            self.last = Place::Field { line, field };
            s.parse::<f64>()
                .map_err(|_| parse_err(self.last, "a number"))
        } else {
            let n = ty.size();
            self.last = Place::Byte(self.start + self.pos);
            if self.pos + n > self.bytes.len() {
                return Err(parse_err(self.last, "more values: the PLY body ends early"));
            }
            let v = ty.read(&self.bytes[self.pos..self.pos + n], self.big);
            self.pos += n;
            Ok(v)
        }
    }
}

/// Stanford PLY (ascii, binary_little_endian, binary_big_endian): the `vertex` element's x,
/// y, z and the `face` element's `vertex_indices` (or `vertex_index`) lists. Errors name the
/// header line, the body's line and field (ASCII) or byte (binary), never the file's text.
pub fn parse_ply(bytes: &[u8]) -> Result<TriMesh, MeshError> {
    let end = bytes
        .windows(10)
        .position(|w| w == b"end_header")
        .ok_or_else(|| parse_err(Place::File, "a PLY header that ends with end_header"))?;
    let header = String::from_utf8_lossy(&bytes[..end]);
    let header_lines = header.lines().count();
    let mut body_start = end + 10;
    while body_start < bytes.len() && (bytes[body_start] == b'\r' || bytes[body_start] == b'\n') {
        body_start += 1;
        if bytes[body_start - 1] == b'\n' {
            break;
        }
    }
    let mut format = None;
    let mut elements: Vec<PlyElement> = Vec::new();
    for (i, raw) in header.lines().enumerate() {
        let t: Vec<&str> = raw.split_whitespace().collect();
        let at = Place::Line(i + 1);
        match t.first().copied() {
            Some("format") => format = Some((t.get(1).map(|s| s.to_string()), at)),
            Some("element") => {
                let count = t
                    .get(2)
                    .and_then(|c| c.parse().ok())
                    .ok_or_else(|| parse_err(at, "element NAME COUNT, COUNT an integer ≥ 0"))?;
                elements.push(PlyElement {
                    name: t.get(1).unwrap_or(&"").to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| parse_err(at, "an element line before any property"))?;
                let prop = if t.get(1) == Some(&"list") {
                    let (Some(ct), Some(it), Some(name)) = (
                        t.get(2).and_then(|s| PlyType::parse(s)),
                        t.get(3).and_then(|s| PlyType::parse(s)),
                        t.get(4),
                    ) else {
                        return Err(parse_err(
                            at,
                            "property list COUNT_TYPE ITEM_TYPE NAME with PLY scalar types",
                        ));
                    };
                    PlyProp {
                        name: name.to_string(),
                        ty: it,
                        list: Some(ct),
                    }
                } else {
                    let (Some(ty), Some(name)) =
                        (t.get(1).and_then(|s| PlyType::parse(s)), t.get(2))
                    else {
                        return Err(parse_err(at, "property TYPE NAME with a PLY scalar type"));
                    };
                    PlyProp {
                        name: name.to_string(),
                        ty,
                        list: None,
                    }
                };
                el.props.push(prop);
            }
            _ => {}
        }
    }
    let (ascii, big) = match format {
        Some((Some(f), _)) if f == "ascii" => (true, false),
        Some((Some(f), _)) if f == "binary_little_endian" => (false, false),
        Some((Some(f), _)) if f == "binary_big_endian" => (false, true),
        other => {
            return Err(parse_err(
                other.map_or(Place::File, |(_, at)| at),
                "format ascii, binary_little_endian or binary_big_endian",
            ))
        }
    };
    let raw_body = &bytes[body_start.min(bytes.len())..];
    let first_body_line = header_lines + 2;
    let tokens: Option<Box<dyn Iterator<Item = (usize, usize, &str)>>> = if ascii {
        let text = std::str::from_utf8(raw_body).map_err(|e| {
            parse_err(
                Place::Byte(body_start + e.valid_up_to()),
                "an ASCII PLY body of text",
            )
        })?;
        Some(Box::new(text.lines().enumerate().flat_map(
            move |(li, l)| {
                l.split_whitespace()
                    .enumerate()
                    .map(move |(fi, t)| (first_body_line + li, fi + 1, t))
            },
        )))
    } else {
        None
    };
    let mut body = Body {
        tokens,
        bytes: raw_body,
        start: body_start,
        pos: 0,
        big,
        last: Place::File,
    };
    let mut m = TriMesh::default();
    for el in &elements {
        let xyz: Vec<Option<usize>> = ["x", "y", "z"]
            .iter()
            .map(|n| el.props.iter().position(|p| p.name == *n))
            .collect();
        if el.name == "vertex" && xyz.iter().any(Option::is_none) {
            return Err(parse_err(
                Place::File,
                "x, y and z properties on the vertex element",
            ));
        }
        for _ in 0..el.count {
            let mut vals = [0.0f64; 3];
            for (pi, p) in el.props.iter().enumerate() {
                match p.list {
                    Some(ct) => {
                        let n = body.next(ct)?;
                        if !(0.0..=1e6).contains(&n) {
                            return Err(parse_err(body.last, "a list length within 0–1000000"));
                        }
                        let at = body.last;
                        let mut idx = Vec::with_capacity(n as usize);
                        for _ in 0..n as usize {
                            idx.push(body.next(p.ty)?);
                        }
                        if el.name == "face"
                            && (p.name == "vertex_indices" || p.name == "vertex_index")
                        {
                            if idx.len() < 3 {
                                return Err(parse_err(at, "a face with at least three corners"));
                            }
                            for k in 1..idx.len() - 1 {
                                m.tris
                                    .push([idx[0] as u32, idx[k] as u32, idx[k + 1] as u32]);
                            }
                        }
                    }
                    None => {
                        let v = body.next(p.ty)?;
                        for (a, x) in xyz.iter().enumerate() {
                            if *x == Some(pi) {
                                vals[a] = v;
                            }
                        }
                    }
                }
            }
            if el.name == "vertex" {
                m.verts.push(vals);
            }
        }
    }
    let n = m.verts.len() as u32;
    if let Some(t) = m.tris.iter().position(|t| t.iter().any(|&i| i >= n)) {
        return Err(parse_err(
            Place::Item {
                what: "triangle",
                index: t,
            },
            format!("vertex indices below the vertex count, {n}"),
        ));
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::super::{obj::parse_obj, tests::CUBE_OBJ};
    use super::*;

    #[test]
    fn ascii_and_binary_ply_read_the_cube() {
        let m = parse_obj(CUBE_OBJ).unwrap();
        let mut ply = format!(
            "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
            m.tris.len()
        );
        for p in &m.verts {
            ply.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
        }
        for t in &m.tris {
            ply.push_str(&format!("3 {} {} {}\n", t[0], t[1], t[2]));
        }
        assert_eq!(parse_ply(ply.as_bytes()).unwrap(), m);
        // the same as binary little-endian
        let mut bply = format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
            m.tris.len()
        )
        .into_bytes();
        for p in &m.verts {
            for x in p {
                bply.extend_from_slice(&(*x as f32).to_le_bytes());
            }
        }
        for t in &m.tris {
            bply.push(3);
            for k in t {
                bply.extend_from_slice(&(*k as i32).to_le_bytes());
            }
        }
        assert_eq!(parse_ply(&bply).unwrap(), m);
    }
}
