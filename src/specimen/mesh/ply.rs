//! The Stanford PLY reader: ASCII, binary little- and big-endian.

use super::{fmt_err, MeshError, TriMesh};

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

/// Stanford PLY (ascii, binary_little_endian, binary_big_endian): the `vertex` element's x,
/// y, z and the `face` element's `vertex_indices` (or `vertex_index`) lists.
pub fn parse_ply(bytes: &[u8]) -> Result<TriMesh, MeshError> {
    let end = bytes
        .windows(10)
        .position(|w| w == b"end_header")
        .ok_or_else(|| fmt_err("no end_header in the PLY header"))?;
    let header = String::from_utf8_lossy(&bytes[..end]);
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
        let bad = |message: String| MeshError::Line {
            line: i + 1,
            message,
        };
        match t.first().copied() {
            Some("format") => format = t.get(1).map(|s| s.to_string()),
            Some("element") => {
                let count = t
                    .get(2)
                    .and_then(|c| c.parse().ok())
                    .ok_or_else(|| bad(format!("bad element line {raw:?}")))?;
                elements.push(PlyElement {
                    name: t.get(1).unwrap_or(&"").to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element".into()))?;
                let prop = if t.get(1) == Some(&"list") {
                    let (Some(ct), Some(it), Some(name)) = (
                        t.get(2).and_then(|s| PlyType::parse(s)),
                        t.get(3).and_then(|s| PlyType::parse(s)),
                        t.get(4),
                    ) else {
                        return Err(bad(format!("bad list property {raw:?}")));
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
                        return Err(bad(format!("bad property {raw:?}")));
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
    let (ascii, big) = match format.as_deref() {
        Some("ascii") => (true, false),
        Some("binary_little_endian") => (false, false),
        Some("binary_big_endian") => (false, true),
        f => return Err(fmt_err(format!("unsupported PLY format {f:?}"))),
    };
    let body = &bytes[body_start.min(bytes.len())..];
    let mut tokens = if ascii {
        Some(
            std::str::from_utf8(body)
                .map_err(|_| fmt_err("ASCII PLY body is not text"))?
                .split_whitespace(),
        )
    } else {
        None
    };
    let mut pos = 0usize;
    let mut next = |ty: PlyType| -> Result<f64, MeshError> {
        if let Some(tk) = tokens.as_mut() {
            let s = tk
                .next()
                .ok_or_else(|| fmt_err("the PLY body ends early"))?;
            s.parse::<f64>()
                .map_err(|_| fmt_err(format!("bad number {s:?} in the PLY body")))
        } else {
            let n = ty.size();
            if pos + n > body.len() {
                return Err(fmt_err("the PLY body ends early"));
            }
            let v = ty.read(&body[pos..pos + n], big);
            pos += n;
            Ok(v)
        }
    };
    let mut m = TriMesh::default();
    for el in &elements {
        let xyz: Vec<Option<usize>> = ["x", "y", "z"]
            .iter()
            .map(|n| el.props.iter().position(|p| p.name == *n))
            .collect();
        for _ in 0..el.count {
            let mut vals = [0.0f64; 3];
            for (pi, p) in el.props.iter().enumerate() {
                match p.list {
                    Some(ct) => {
                        let n = next(ct)?;
                        if !(0.0..=1e6).contains(&n) {
                            return Err(fmt_err(format!("bad list length {n}")));
                        }
                        let mut idx = Vec::with_capacity(n as usize);
                        for _ in 0..n as usize {
                            idx.push(next(p.ty)?);
                        }
                        if el.name == "face"
                            && (p.name == "vertex_indices" || p.name == "vertex_index")
                        {
                            if idx.len() < 3 {
                                return Err(fmt_err("a face needs at least three corners"));
                            }
                            for k in 1..idx.len() - 1 {
                                m.tris
                                    .push([idx[0] as u32, idx[k] as u32, idx[k + 1] as u32]);
                            }
                        }
                    }
                    None => {
                        let v = next(p.ty)?;
                        for (a, x) in xyz.iter().enumerate() {
                            if *x == Some(pi) {
                                vals[a] = v;
                            }
                        }
                    }
                }
            }
            if el.name == "vertex" {
                if xyz.iter().any(Option::is_none) {
                    return Err(fmt_err("the vertex element lacks x, y or z"));
                }
                m.verts.push(vals);
            }
        }
    }
    let n = m.verts.len() as u32;
    if let Some(t) = m.tris.iter().find(|t| t.iter().any(|&i| i >= n)) {
        return Err(fmt_err(format!("a face refers to vertex {:?} of {n}", t)));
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
