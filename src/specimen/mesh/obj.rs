//! The Wavefront OBJ reader.

use super::{MeshError, TriMesh};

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_obj_face_names_the_line() {
        let e = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap_err();
        assert!(matches!(e, MeshError::Line { line: 3, .. }), "{e}");
    }
}
