//! Closed surface meshes (OBJ, PLY, STL) voxelized as solids.
//!
//! Inside is decided by the generalized winding number w(q) = Σ Ω_t(q) / 4π over the
//! triangles t (Jacobson et al. 2013), Ω_t the signed solid angle of t seen from q
//! (van Oosterom & Strackee 1983). It is 1 inside and 0 outside a closed, outward-oriented
//! mesh, and degrades gracefully near small holes; |w| > ½ is inside (either orientation).
//! A bounding volume hierarchy makes it fast: a cluster far from q (distance > 2 × its
//! radius) contributes its dipole term N·(p − q) / (4π |p − q|³), N the cluster's summed area
//! vector (Barill et al. 2018).
//!
//! Voxels farther than half a voxel diagonal from the surface are inside or outside by w at
//! their centre; closer ones get coverage ½ − D / v from the signed distance D at their
//! centre (exact for faces aligned with the axes; for any flat face the error is odd in D, so
//! volumes stay unbiased). A mesh is refused when it is too open to have an inside: no voxel
//! inside, or over 2 % of the voxels away from the surface with ¼ < |w| < ¾.

use super::grid::Grid;
use super::neuron::{Lattice, Placement};
use super::shapes::{self, Fill};
use std::collections::HashMap;
use thiserror::Error;

/// Why a mesh could not be read or voxelized.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeshError {
    #[error("line {line}: {message}")]
    Line { line: usize, message: String },
    #[error("{0}")]
    Format(String),
    #[error("the mesh holds no triangles")]
    Empty,
    #[error("the mesh is not closed enough to define an inside: {boundary_edges} boundary edges (of {edges}), and {ambiguous_percent:.1}% of the voxels off its surface have a winding number between 1/4 and 3/4")]
    NotClosed {
        boundary_edges: usize,
        edges: usize,
        ambiguous_percent: f64,
    },
}

/// A triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub verts: Vec<[f64; 3]>,
    pub tris: Vec<[u32; 3]>,
}

fn fmt_err(m: impl Into<String>) -> MeshError {
    MeshError::Format(m.into())
}

/// Parses a mesh; the format comes from the file name's extension.
pub fn parse(name: &str, bytes: &[u8]) -> Result<TriMesh, MeshError> {
    let lower = name.to_ascii_lowercase();
    let m = if lower.ends_with(".obj") {
        parse_obj(&String::from_utf8_lossy(bytes))?
    } else if lower.ends_with(".stl") {
        parse_stl(bytes)?
    } else if lower.ends_with(".ply") {
        parse_ply(bytes)?
    } else {
        return Err(fmt_err(
            "unknown mesh format: the name must end in .obj, .ply or .stl",
        ));
    };
    if m.tris.is_empty() {
        return Err(MeshError::Empty);
    }
    Ok(m)
}

/// Wavefront OBJ: `v x y z`, and `f` polygons (fan-triangulated) whose corners are `i`,
/// `i/t`, `i//n` or `i/t/n`, 1-based or negative (relative to the end).
pub fn parse_obj(text: &str) -> Result<TriMesh, MeshError> {
    let mut m = TriMesh::default();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut it = line.split_whitespace();
        let bad = |message: String| MeshError::Line {
            line: i + 1,
            message,
        };
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).map_while(|t| t.parse().ok()).collect();
                if c.len() != 3 || c.iter().any(|x| !x.is_finite()) {
                    return Err(bad(format!(
                        "a vertex needs three finite numbers: {line:?}"
                    )));
                }
                m.verts.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let mut idx = Vec::new();
                for t in it {
                    let first = t.split('/').next().unwrap_or("");
                    let k: i64 = first
                        .parse()
                        .map_err(|_| bad(format!("bad face corner {t:?}")))?;
                    let n = m.verts.len() as i64;
                    let j = if k < 0 { n + k } else { k - 1 };
                    if j < 0 || j >= n {
                        return Err(bad(format!(
                            "face corner {k} refers to no vertex (there are {n} so far)"
                        )));
                    }
                    idx.push(j as u32);
                }
                if idx.len() < 3 {
                    return Err(bad("a face needs at least three corners".into()));
                }
                for k in 1..idx.len() - 1 {
                    m.tris.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(m)
}

/// Merges vertices with identical coordinates (STL stores each triangle's corners apart).
fn weld(points: Vec<[f64; 3]>) -> TriMesh {
    let mut map: HashMap<[u64; 3], u32> = HashMap::new();
    let mut m = TriMesh::default();
    let mut corner = Vec::with_capacity(points.len());
    for p in points {
        let key = p.map(|x| (x + 0.0).to_bits());
        let id = *map.entry(key).or_insert_with(|| {
            m.verts.push(p);
            (m.verts.len() - 1) as u32
        });
        corner.push(id);
    }
    m.tris = corner.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    m
}

/// STL, binary (80-byte header, count, 50 bytes per triangle) or ASCII (`vertex x y z`).
pub fn parse_stl(bytes: &[u8]) -> Result<TriMesh, MeshError> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if 84 + 50 * n == bytes.len() {
            let mut pts = Vec::with_capacity(3 * n);
            for t in 0..n {
                let base = 84 + 50 * t + 12;
                for v in 0..3 {
                    let p: [f64; 3] = std::array::from_fn(|k| {
                        let o = base + 12 * v + 4 * k;
                        f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
                            as f64
                    });
                    if p.iter().any(|x| !x.is_finite()) {
                        return Err(fmt_err(format!("triangle {t}: a vertex is not finite")));
                    }
                    pts.push(p);
                }
            }
            return Ok(weld(pts));
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        fmt_err("neither a binary STL (size does not match its triangle count) nor ASCII")
    })?;
    let mut pts = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let mut it = raw.split_whitespace();
        if it.next() == Some("vertex") {
            let c: Vec<f64> = it.map_while(|t| t.parse().ok()).collect();
            if c.len() != 3 || c.iter().any(|x| !x.is_finite()) {
                return Err(MeshError::Line {
                    line: i + 1,
                    message: format!("a vertex needs three finite numbers: {:?}", raw.trim()),
                });
            }
            pts.push([c[0], c[1], c[2]]);
        }
    }
    if pts.len() % 3 != 0 {
        return Err(fmt_err(format!(
            "{} vertices: not a whole number of triangles",
            pts.len()
        )));
    }
    Ok(weld(pts))
}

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

impl TriMesh {
    /// The mesh moved into the specimen: p' = position + R · (scale · p).
    pub fn placed(&self, place: &Placement) -> TriMesh {
        TriMesh {
            verts: self
                .verts
                .iter()
                .map(|p| place.apply(*p, [0.0; 3]))
                .collect(),
            tris: self.tris.clone(),
        }
    }

    /// Edges used by exactly one triangle, and all edges.
    pub fn boundary_edges(&self) -> (usize, usize) {
        let mut count: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &self.tris {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        (count.values().filter(|&&c| c == 1).count(), count.len())
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn len(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Signed solid angle of triangle (a, b, c) seen from q (van Oosterom & Strackee 1983):
/// tan(Ω/2) = a·(b×c) / (|a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|), corners relative to q.
fn solid_angle(q: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let (a, b, c) = (sub(a, q), sub(b, q), sub(c, q));
    let (la, lb, lc) = (len(a), len(b), len(c));
    let num = dot(a, cross(b, c));
    let den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    2.0 * num.atan2(den)
}

/// Squared distance from p to triangle (a, b, c) (closest point by Voronoi regions,
/// Ericson, Real-Time Collision Detection §5.1.5).
fn dist2_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    let closest = |x: [f64; 3]| dot(sub(p, x), sub(p, x));
    if d1 <= 0.0 && d2 <= 0.0 {
        return closest(a);
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return closest(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return closest([0, 1, 2].map(|k| a[k] + v * ab[k]));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return closest(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return closest([0, 1, 2].map(|k| a[k] + w * ac[k]));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return closest([0, 1, 2].map(|k| b[k] + w * (c[k] - b[k])));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    closest([0, 1, 2].map(|k| a[k] + ab[k] * v + ac[k] * w))
}

struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    /// Area-weighted centroid and the radius of a ball about it holding the cluster.
    centre: [f64; 3],
    radius: f64,
    /// Σ ½ (b − a) × (c − a).
    area: [f64; 3],
    /// Leaf: triangles [first, first + count) of the ordered list; inner: children.
    first: u32,
    count: u32,
    left: u32,
    right: u32,
}

/// A bounding volume hierarchy over a mesh's triangles.
pub struct Bvh<'a> {
    mesh: &'a TriMesh,
    order: Vec<u32>,
    nodes: Vec<Node>,
}

const LEAF: usize = 8;
const FAR: f64 = 2.0;

impl<'a> Bvh<'a> {
    pub fn new(mesh: &'a TriMesh) -> Self {
        let mut b = Bvh {
            mesh,
            order: (0..mesh.tris.len() as u32).collect(),
            nodes: Vec::new(),
        };
        let n = b.order.len();
        b.build(0, n);
        b
    }

    fn tri(&self, t: u32) -> [[f64; 3]; 3] {
        let i = self.mesh.tris[t as usize];
        i.map(|k| self.mesh.verts[k as usize])
    }

    fn build(&mut self, first: usize, end: usize) -> u32 {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut area = [0.0; 3];
        let mut wsum = 0.0;
        let mut centre = [0.0; 3];
        for &t in &self.order[first..end] {
            let [a, b, c] = self.tri(t);
            for p in [a, b, c] {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let n = cross(sub(b, a), sub(c, a)).map(|x| x / 2.0);
            let w = len(n).max(1e-300);
            for k in 0..3 {
                area[k] += n[k];
                centre[k] += w * (a[k] + b[k] + c[k]) / 3.0;
            }
            wsum += w;
        }
        centre = centre.map(|x| x / wsum);
        let radius = self.order[first..end]
            .iter()
            .flat_map(|&t| self.tri(t))
            .map(|p| len(sub(p, centre)))
            .fold(0.0, f64::max);
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            lo,
            hi,
            centre,
            radius,
            area,
            first: first as u32,
            count: (end - first) as u32,
            left: 0,
            right: 0,
        });
        if end - first > LEAF {
            let axis = (0..3)
                .max_by(|&x, &y| (hi[x] - lo[x]).total_cmp(&(hi[y] - lo[y])))
                .unwrap_or(0);
            let mesh = self.mesh;
            let key = |t: u32| {
                let i = mesh.tris[t as usize];
                i.iter().map(|&k| mesh.verts[k as usize][axis]).sum::<f64>()
            };
            let mid = (first + end) / 2;
            self.order[first..end]
                .select_nth_unstable_by(mid - first, |&x, &y| key(x).total_cmp(&key(y)));
            let l = self.build(first, mid);
            let r = self.build(mid, end);
            let node = &mut self.nodes[id as usize];
            node.left = l;
            node.right = r;
            node.count = 0;
        }
        id
    }

    /// The generalized winding number at q.
    pub fn winding(&self, q: [f64; 3]) -> f64 {
        let mut stack = vec![0u32];
        let mut omega = 0.0;
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            let d = sub(n.centre, q);
            let r = len(d);
            if r > FAR * n.radius && r > 0.0 {
                omega += dot(n.area, d) / (r * r * r);
                continue;
            }
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    let [a, b, c] = self.tri(t);
                    omega += solid_angle(q, a, b, c);
                }
            } else {
                stack.push(n.left);
                stack.push(n.right);
            }
        }
        omega / (4.0 * std::f64::consts::PI)
    }

    /// Distance from q to the surface when below `cutoff`, else `cutoff`.
    pub fn distance(&self, q: [f64; 3], cutoff: f64) -> f64 {
        let mut best2 = cutoff * cutoff;
        let mut stack = vec![0u32];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            let box2: f64 = (0..3)
                .map(|k| {
                    let e = (n.lo[k] - q[k]).max(q[k] - n.hi[k]).max(0.0);
                    e * e
                })
                .sum();
            if box2 >= best2 {
                continue;
            }
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    let [a, b, c] = self.tri(t);
                    best2 = best2.min(dist2_triangle(q, a, b, c));
                }
            } else {
                stack.push(n.left);
                stack.push(n.right);
            }
        }
        best2.sqrt()
    }
}

/// One z slice's (voxel, coverage) list, voxels off the surface with an ambiguous winding
/// number, and voxels off the surface inside.
type Slice = (Vec<([usize; 3], f64)>, usize, usize);

/// Solid-voxelizes a placed mesh into `g` (see the module doc).
pub fn fill(g: &mut Grid, m: &TriMesh, fill: Fill, _salt: u64) -> Result<(), MeshError> {
    use rayon::prelude::*;
    let bvh = Bvh::new(m);
    let lat = Lattice::of(g);
    let v = lat.voxel;
    let h = v * 3f64.sqrt() / 2.0;
    let root = &bvh.nodes[0];
    let r = [0, 1, 2].map(|k| lat.range(k, root.lo[k] - h, root.hi[k] + h));
    // per z slice in parallel: (voxel, coverage), and the count of ambiguous voxels
    let slices: Vec<Slice> = (r[2].0..r[2].1)
        .into_par_iter()
        .map(|iz| {
            let mut out = Vec::new();
            let (mut ambiguous, mut off_surface_inside) = (0, 0);
            for iy in r[1].0..r[1].1 {
                for ix in r[0].0..r[0].1 {
                    let c = [
                        lat.origin[0] + (ix as f64 + 0.5) * v,
                        lat.origin[1] + (iy as f64 + 0.5) * v,
                        lat.origin[2] + (iz as f64 + 0.5) * v,
                    ];
                    let w = bvh.winding(c).abs();
                    let inside = w > 0.5;
                    let d = bvh.distance(c, h);
                    let cov = if d >= h {
                        if (0.25..0.75).contains(&w) {
                            ambiguous += 1;
                        }
                        if inside {
                            off_surface_inside += 1;
                        }
                        if inside {
                            1.0
                        } else {
                            0.0
                        }
                    } else {
                        let sd = if inside { -d } else { d };
                        (0.5 - sd / v).clamp(0.0, 1.0)
                    };
                    if cov > 0.0 {
                        out.push(([ix, iy, iz], cov));
                    }
                }
            }
            (out, ambiguous, off_surface_inside)
        })
        .collect();
    let ambiguous: usize = slices.iter().map(|s| s.1).sum();
    let inside: usize = slices.iter().map(|s| s.2).sum();
    let (boundary_edges, edges) = m.boundary_edges();
    let frac = ambiguous as f64 / (ambiguous + inside).max(1) as f64;
    let covered: usize = slices.iter().map(|s| s.0.len()).sum();
    if boundary_edges > 0 && (frac > 0.02 || covered == 0) {
        return Err(MeshError::NotClosed {
            boundary_edges,
            edges,
            ambiguous_percent: 100.0 * frac,
        });
    }
    for (list, _, _) in slices {
        for (i, cov) in list {
            shapes::write(g, i, fill, cov);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const CUBE_OBJ: &str =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

    #[test]
    fn winding_number_is_one_inside_a_closed_cube_and_zero_outside() {
        let m = parse_obj(CUBE_OBJ).unwrap();
        assert_eq!(m.tris.len(), 12);
        assert_eq!(m.boundary_edges().0, 0);
        let b = Bvh::new(&m);
        assert!((b.winding([0.5, 0.5, 0.5]).abs() - 1.0).abs() < 1e-9);
        assert!(b.winding([2.0, 0.5, 0.5]).abs() < 1e-9);
        assert!((b.distance([0.5, 0.5, 0.5], 10.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn stl_ascii_and_binary_weld_to_the_same_mesh_and_ply_reads() {
        let m = parse_obj(CUBE_OBJ).unwrap();
        let mut ascii = String::from("solid c\n");
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&(m.tris.len() as u32).to_le_bytes());
        for t in &m.tris {
            ascii.push_str(" facet normal 0 0 0\n  outer loop\n");
            bin.extend_from_slice(&[0u8; 12]);
            for &k in t {
                let p = m.verts[k as usize];
                ascii.push_str(&format!("   vertex {} {} {}\n", p[0], p[1], p[2]));
                for x in p {
                    bin.extend_from_slice(&(x as f32).to_le_bytes());
                }
            }
            ascii.push_str("  endloop\n endfacet\n");
            bin.extend_from_slice(&[0u8; 2]);
        }
        let a = parse_stl(ascii.as_bytes()).unwrap();
        let b = parse_stl(&bin).unwrap();
        assert_eq!(a.verts.len(), 8);
        assert_eq!(a, b);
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

    #[test]
    fn bad_obj_face_names_the_line() {
        let e = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap_err();
        assert!(matches!(e, MeshError::Line { line: 3, .. }), "{e}");
    }
}
