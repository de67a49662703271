//! The STL reader, binary and ASCII.

use super::{parse_err, vertex_xyz, MeshError, TriMesh};
use crate::files::Place;
use std::collections::HashMap;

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
                        return Err(parse_err(
                            Place::Item {
                                what: "triangle",
                                index: t,
                            },
                            "three vertices of finite numbers",
                        ));
                    }
                    pts.push(p);
                }
            }
            return Ok(weld(pts));
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        parse_err(
            Place::Byte(e.valid_up_to()),
            "a binary STL (84 + 50 bytes per triangle of its count) or ASCII text",
        )
    })?;
    let mut pts = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let mut it = raw.split_whitespace();
        if it.next() == Some("vertex") {
            pts.push(vertex_xyz(
                &mut it,
                i + 1,
                "three finite numbers for a vertex (vertex x y z)",
            )?);
        }
    }
    if pts.len() % 3 != 0 {
        return Err(parse_err(
            Place::File,
            format!(
                "a whole number of triangles (three vertices each), found {} vertices",
                pts.len()
            ),
        ));
    }
    Ok(weld(pts))
}

#[cfg(test)]
mod tests {
    use super::super::{obj::parse_obj, tests::CUBE_OBJ};
    use super::*;

    #[test]
    fn stl_ascii_and_binary_weld_to_the_same_mesh() {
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
    }
}
