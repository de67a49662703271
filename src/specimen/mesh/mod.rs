//! Closed surface meshes (OBJ, PLY, STL) voxelized as solids.
//!
//! The readers ([`obj`], [`ply`], [`stl`]) give a [`TriMesh`]; [`fill`] voxelizes it by the
//! winding number along vertical lines (exact inside lengths, unbiased coverage), nonzero
//! inside either orientation, duplicated faces and faces shared by several solids; where
//! a line passes a hole or a fin, by the generalized winding number, which degrades
//! gracefully there (|w| > ½ is inside); both through a bounding volume hierarchy ([`bvh`]).

mod bvh;
mod fill;
mod obj;
mod ply;
mod stl;

pub use bvh::Bvh;
pub use fill::fill;
pub use obj::parse_obj;
pub use ply::parse_ply;
pub use stl::parse_stl;

use super::neuron::Placement;
use crate::files::{ParseError, Place};
use std::collections::HashMap;
use thiserror::Error;

/// Why a mesh could not be read or voxelized. A reader's error says where (line and field,
/// byte, or triangle) and what was expected, never what the file holds.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeshError {
    #[error("{0}")]
    Parse(#[from] ParseError),
    #[error("unknown mesh format: the name must end in .obj, .ply or .stl")]
    UnknownFormat,
    #[error("the mesh holds no triangles")]
    Empty,
    #[error("the mesh is not closed enough to define an inside: {boundary_edges} boundary edges (of {edges}), and {ambiguous_percent:.1}% of the length its lines found inside or ambiguous has a winding number between 1/4 and 3/4")]
    NotClosed {
        boundary_edges: usize,
        edges: usize,
        ambiguous_percent: f64,
    },
}

/// What one voxelized mesh became (specimen.json's `meshes`).
#[derive(Clone, Debug, serde::Serialize)]
pub struct MeshRecord {
    pub label: u32,
    pub dye: String,
    pub source: String,
    /// The volume the placed mesh encloses, |Σ a · (b × c)| / 6 over its triangles
    /// (divergence theorem; a region enclosed twice, as by duplicated faces, counts twice), µm³.
    pub mesh_volume_um3: f64,
    /// Σ coverage × voxel volume inside the block, before overlaps with later objects, µm³.
    pub voxelized_volume_um3: f64,
    /// Where the mesh's bounding box lies against the block.
    pub crop: super::crop::Crop,
}

/// A triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub verts: Vec<[f64; 3]>,
    pub tris: Vec<[u32; 3]>,
}

/// The three finite coordinates that follow a line's keyword (fields 2–4 of line `line`);
/// an error names the field and `expected`, never the text.
pub(super) fn vertex_xyz<'a>(
    fields: &mut impl Iterator<Item = &'a str>,
    line: usize,
    expected: &str,
) -> Result<[f64; 3], MeshError> {
    let mut p = [0.0; 3];
    for (k, pk) in p.iter_mut().enumerate() {
        match fields.next().and_then(|t| t.parse::<f64>().ok()) {
            Some(x) if x.is_finite() => *pk = x,
            _ => return Err(parse_err(Place::Field { line, field: k + 2 }, expected)),
        }
    }
    Ok(p)
}

/// A reader's error at `at`, expecting `expected`.
pub(super) fn parse_err(at: Place, expected: impl Into<String>) -> MeshError {
    MeshError::Parse(ParseError::new(at, expected))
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
        return Err(MeshError::UnknownFormat);
    };
    if m.tris.is_empty() {
        return Err(MeshError::Empty);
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

    /// The box holding every vertex: (lo, hi).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.verts {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// The enclosed volume |Σ a · (b × c)| / 6 (divergence theorem).
    pub fn volume(&self) -> f64 {
        let v = |k: u32| glam::DVec3::from_array(self.verts[k as usize]);
        let six: f64 = self
            .tris
            .iter()
            .map(|t| v(t[0]).dot(v(t[1]).cross(v(t[2]))))
            .sum();
        six.abs() / 6.0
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

#[cfg(test)]
pub(super) mod tests {
    /// A unit cube, outward-oriented, with quadrilateral faces.
    pub const CUBE_OBJ: &str =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
}
