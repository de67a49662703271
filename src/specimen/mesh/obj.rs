//! The Wavefront OBJ reader.

use super::{parse_err, vertex_xyz, MeshError, TriMesh};
use crate::files::Place;

/// Wavefront OBJ: `v x y z`, and `f` polygons (fan-triangulated) whose corners are `i`,
/// `i/t`, `i//n` or `i/t/n`, 1-based or negative (relative to the end).
pub fn parse_obj(text: &str) -> Result<TriMesh, MeshError> {
    let mut m = TriMesh::default();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut it = line.split_whitespace();
        // errors name the line and field (the keyword is field 1), never the text
        let at = |field: usize| Place::Field { line: i + 1, field };
        match it.next() {
            Some("v") => m.verts.push(vertex_xyz(
                &mut it,
                i + 1,
                "three finite numbers for a vertex (v x y z)",
            )?),
            Some("f") => {
                let mut idx = Vec::new();
                for (c, t) in it.enumerate() {
                    let first = t.split('/').next().unwrap_or("");
                    let n = m.verts.len() as i64;
                    let Ok(k) = first.parse::<i64>() else {
                        return Err(parse_err(
                            at(c + 2),
                            "a face corner: a vertex index, as i, i/t, i//n or i/t/n",
                        ));
                    };
                    let j = if k < 0 { n + k } else { k - 1 };
                    if j < 0 || j >= n {
                        return Err(parse_err(
                            at(c + 2),
                            format!("a face corner that refers to one of the {n} vertices defined so far"),
                        ));
                    }
                    idx.push(j as u32);
                }
                if idx.len() < 3 {
                    return Err(parse_err(
                        Place::Line(i + 1),
                        "a face with at least three corners",
                    ));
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
        assert!(e.to_string().starts_with("line 3, field 4:"), "{e}");
    }
}
