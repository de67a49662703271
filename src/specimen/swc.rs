//! The SWC reader (the NeuroMorpho.Org format): one point per line,
//! `id type x y z radius parent`, `#` comments, parent −1 for the root.
//!
//! The reader checks what the voxelizer relies on and names the line at fault: seven numeric
//! columns with integer id, type and parent; unique ids; every parent defined, and defined
//! before its children; no cycles; a single root; radii > 0. The soma is recognised in the
//! three conventions found in the wild (see [`Soma`]).

use thiserror::Error;

/// SWC structure identifiers (the standard's `type` column).
pub mod kind {
    pub const SOMA: u8 = 1;
    pub const AXON: u8 = 2;
    pub const BASAL: u8 = 3;
    pub const APICAL: u8 = 4;
}

/// What is wrong with an SWC file, with the 1-based line number.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("line {line}: {kind}")]
pub struct SwcError {
    pub line: usize,
    pub kind: SwcErrorKind,
}

/// The kinds of malformed SWC input.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SwcErrorKind {
    #[error("expected 7 columns (id type x y z radius parent), got {0}")]
    Columns(usize),
    #[error("column {column} ({name}) must be {expected}, got {got:?}")]
    BadValue {
        column: usize,
        name: &'static str,
        expected: &'static str,
        got: String,
    },
    #[error("id {id} is used twice (first on line {first_line})")]
    DuplicateId { id: i64, first_line: usize },
    #[error("radius must be > 0, got {0} (for archived files with negative radii, \"negative_radii\": \"absolute\" reads |r|)")]
    NonPositiveRadius(f64),
    #[error("parent {parent} of point {id} is not defined anywhere in the file")]
    MissingParent { id: i64, parent: i64 },
    #[error("parent {parent} of point {id} is defined later, on line {parent_line}: parents must come before their children")]
    ForwardParent {
        id: i64,
        parent: i64,
        parent_line: usize,
    },
    #[error("point {id} is its own ancestor (cycle: {cycle})")]
    Cycle { id: i64, cycle: String },
    #[error("a second root (parent -1): point {id}; the first root is on line {first_line}")]
    SeveralRoots { id: i64, first_line: usize },
    #[error("the file holds no points")]
    Empty,
}

/// One point of a reconstruction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// The SWC `type`: 1 soma, 2 axon, 3 basal dendrite, 4 apical dendrite, others.
    pub kind: u8,
    /// Position, in the file's units (µm for NeuroMorpho.Org).
    pub pos: [f64; 3],
    pub radius: f64,
    /// Index of the parent in `points` (always smaller than this point's index).
    pub parent: Option<usize>,
}

/// How the soma is described.
#[derive(Clone, Debug, PartialEq)]
pub enum Soma {
    /// No soma point: the neurites alone.
    None,
    /// One soma point: a sphere of its radius.
    Sphere { center: [f64; 3], radius: f64 },
    /// A chain of soma points read as a stack of frusta (the "soma cylinders" convention);
    /// indices into `points`, each linked to its parent in the chain.
    Cylinders(Vec<usize>),
}

/// A parsed neuron: points in file order (parents first) and its soma.
#[derive(Clone, Debug, PartialEq)]
pub struct Morphology {
    pub points: Vec<Point>,
    pub soma: Soma,
}

struct Row {
    line: usize,
    id: i64,
    kind: u8,
    pos: [f64; 3],
    radius: f64,
    parent: i64,
}

fn parse_row(line_no: usize, text: &str, abs_negative: bool) -> Result<Row, SwcError> {
    let fail = |kind| SwcError {
        line: line_no,
        kind,
    };
    let cols: Vec<&str> = text.split_whitespace().collect();
    if cols.len() != 7 {
        return Err(fail(SwcErrorKind::Columns(cols.len())));
    }
    const NAMES: [&str; 7] = ["id", "type", "x", "y", "z", "radius", "parent"];
    let int = |k: usize| -> Result<i64, SwcError> {
        cols[k].parse::<i64>().map_err(|_| {
            fail(SwcErrorKind::BadValue {
                column: k + 1,
                name: NAMES[k],
                expected: "an integer",
                got: cols[k].to_string(),
            })
        })
    };
    let num = |k: usize| -> Result<f64, SwcError> {
        match cols[k].parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(fail(SwcErrorKind::BadValue {
                column: k + 1,
                name: NAMES[k],
                expected: "a finite number",
                got: cols[k].to_string(),
            })),
        }
    };
    let id = int(0)?;
    let kind = int(1)?;
    if !(0..=255).contains(&kind) {
        return Err(fail(SwcErrorKind::BadValue {
            column: 2,
            name: "type",
            expected: "an integer within 0–255",
            got: cols[1].to_string(),
        }));
    }
    let pos = [num(2)?, num(3)?, num(4)?];
    let mut radius = num(5)?;
    let parent = int(6)?;
    if abs_negative && radius < 0.0 {
        radius = -radius;
    }
    if radius <= 0.0 {
        return Err(fail(SwcErrorKind::NonPositiveRadius(radius)));
    }
    if id < 0 {
        return Err(fail(SwcErrorKind::BadValue {
            column: 1,
            name: "id",
            expected: "a non-negative integer",
            got: cols[0].to_string(),
        }));
    }
    Ok(Row {
        line: line_no,
        id,
        kind: kind as u8,
        pos,
        radius,
        parent,
    })
}

/// Parses SWC text. Every error names the line (1-based) it was found on.
pub fn parse(text: &str) -> Result<Morphology, SwcError> {
    parse_with(text, false)
}

/// Parses SWC text; with `abs_negative_radii`, a negative radius is read as its absolute
/// value (some archived reconstructions store radii with a stray sign), zero stays an error.
pub fn parse_with(text: &str, abs_negative_radii: bool) -> Result<Morphology, SwcError> {
    use std::collections::HashMap;
    let mut rows = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        rows.push(parse_row(i + 1, content, abs_negative_radii)?);
    }
    if rows.is_empty() {
        return Err(SwcError {
            line: text.lines().count().max(1),
            kind: SwcErrorKind::Empty,
        });
    }
    let mut index: HashMap<i64, usize> = HashMap::with_capacity(rows.len());
    for (k, r) in rows.iter().enumerate() {
        if let Some(&first) = index.get(&r.id) {
            return Err(SwcError {
                line: r.line,
                kind: SwcErrorKind::DuplicateId {
                    id: r.id,
                    first_line: rows[first].line,
                },
            });
        }
        index.insert(r.id, k);
    }
    // parents exist; roots
    let mut first_root: Option<usize> = None;
    for r in &rows {
        if r.parent < 0 {
            if let Some(f) = first_root {
                return Err(SwcError {
                    line: r.line,
                    kind: SwcErrorKind::SeveralRoots {
                        id: r.id,
                        first_line: rows[f].line,
                    },
                });
            }
            first_root = index.get(&r.id).copied();
        } else if !index.contains_key(&r.parent) {
            return Err(SwcError {
                line: r.line,
                kind: SwcErrorKind::MissingParent {
                    id: r.id,
                    parent: r.parent,
                },
            });
        }
    }
    // cycles: follow parents with a three-state mark (0 unseen, 1 on the current path, 2 done)
    let mut mark = vec![0u8; rows.len()];
    for start in 0..rows.len() {
        let mut path = Vec::new();
        let mut k = start;
        loop {
            if mark[k] == 2 {
                break;
            }
            if mark[k] == 1 {
                let pos = path.iter().position(|&p| p == k).unwrap_or(0);
                let ids: Vec<String> = path[pos..]
                    .iter()
                    .chain(std::iter::once(&k))
                    .map(|&p| rows[p].id.to_string())
                    .collect();
                return Err(SwcError {
                    line: rows[k].line,
                    kind: SwcErrorKind::Cycle {
                        id: rows[k].id,
                        cycle: ids.join(" → "),
                    },
                });
            }
            mark[k] = 1;
            path.push(k);
            match index.get(&rows[k].parent) {
                Some(&p) if rows[k].parent >= 0 => k = p,
                _ => break,
            }
        }
        for p in path {
            mark[p] = 2;
        }
    }
    if first_root.is_none() {
        // unreachable after the cycle check (a finite forest has a root), kept as a guard
        return Err(SwcError {
            line: rows[0].line,
            kind: SwcErrorKind::Cycle {
                id: rows[0].id,
                cycle: "no root".into(),
            },
        });
    }
    // parents before children
    let mut points = Vec::with_capacity(rows.len());
    for (k, r) in rows.iter().enumerate() {
        let parent = if r.parent < 0 {
            None
        } else {
            let p = index[&r.parent];
            if p > k {
                return Err(SwcError {
                    line: r.line,
                    kind: SwcErrorKind::ForwardParent {
                        id: r.id,
                        parent: r.parent,
                        parent_line: rows[p].line,
                    },
                });
            }
            Some(p)
        };
        points.push(Point {
            kind: r.kind,
            pos: r.pos,
            radius: r.radius,
            parent,
        });
    }
    let soma = soma_of(&points);
    Ok(Morphology { points, soma })
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Recognises the soma convention from the soma points (type 1):
/// - one point: a sphere of its radius;
/// - three points, the second and third at ± r from the first along one axis with the same
///   radius r (NeuroMorpho.Org's standardised three-point soma): a sphere of radius r at the
///   first point;
/// - a closed outline (the last soma point back near the first, as Neurolucida contours
///   are): a sphere at the outline's centroid whose radius is the mean distance of the
///   outline's points to it (NeuroM's simple-contour soma);
/// - any other chain of soma points: a stack of frusta between consecutive points.
fn soma_of(points: &[Point]) -> Soma {
    let soma: Vec<usize> = (0..points.len())
        .filter(|&k| points[k].kind == kind::SOMA)
        .collect();
    match soma.len() {
        0 => Soma::None,
        1 => Soma::Sphere {
            center: points[soma[0]].pos,
            radius: points[soma[0]].radius,
        },
        n => {
            let p = |k: usize| points[soma[k]];
            if n == 3 {
                let (a, b, c) = (p(0), p(1), p(2));
                let r = a.radius;
                let tol = 1e-3 * r.max(1e-6) + 1e-6;
                let same_r = (b.radius - r).abs() <= tol && (c.radius - r).abs() <= tol;
                let offsets = (dist(a.pos, b.pos) - r).abs() <= tol.max(0.01 * r)
                    && (dist(a.pos, c.pos) - r).abs() <= tol.max(0.01 * r);
                let opposite = (0..3)
                    .all(|k| ((b.pos[k] + c.pos[k]) / 2.0 - a.pos[k]).abs() <= tol.max(0.01 * r));
                if same_r && offsets && opposite {
                    return Soma::Sphere {
                        center: a.pos,
                        radius: r,
                    };
                }
            }
            let spacing: f64 =
                (1..n).map(|k| dist(p(k).pos, p(k - 1).pos)).sum::<f64>() / (n - 1) as f64;
            let closed = n >= 4 && dist(p(0).pos, p(n - 1).pos) <= 2.0 * spacing;
            if closed {
                let mut c = [0.0; 3];
                for k in 0..n {
                    for (ax, ck) in c.iter_mut().enumerate() {
                        *ck += p(k).pos[ax] / n as f64;
                    }
                }
                let radius = (0..n).map(|k| dist(p(k).pos, c)).sum::<f64>() / n as f64;
                Soma::Sphere {
                    center: c,
                    radius: radius.max(1e-3),
                }
            } else {
                Soma::Cylinders(soma)
            }
        }
    }
}

impl Morphology {
    /// Centre of the soma, or of the root point when there is no soma.
    pub fn anchor(&self) -> [f64; 3] {
        match &self.soma {
            Soma::Sphere { center, .. } => *center,
            Soma::Cylinders(k) => {
                let n = k.len() as f64;
                [0, 1, 2].map(|a| k.iter().map(|&i| self.points[i].pos[a]).sum::<f64>() / n)
            }
            Soma::None => self.points.first().map_or([0.0; 3], |p| p.pos),
        }
    }

    /// Whether the soma is a sphere (the one-point, three-point and contour conventions).
    pub fn soma_sphere(&self) -> Option<([f64; 3], f64)> {
        match self.soma {
            Soma::Sphere { center, radius } => Some((center, radius)),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_blank_lines_and_inline_comments_are_skipped() {
        let m = parse("# header\n\n1 1 0 0 0 5 -1 # soma\n 2 3 10 0 0 1 1\n").unwrap();
        assert_eq!(m.points.len(), 2);
        assert_eq!(m.points[1].parent, Some(0));
        assert_eq!(
            m.soma,
            Soma::Sphere {
                center: [0.0; 3],
                radius: 5.0
            }
        );
    }

    #[test]
    fn bad_number_names_column_and_line() {
        let e = parse("1 1 0 0 0 5 -1\n2 3 1.0 abc 0 1 1\n").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.to_string().contains("column 4 (y)"), "{e}");
    }

    #[test]
    fn non_integer_parent_is_refused() {
        let e = parse("1 1 0 0 0 5 -1\n2 3 1 0 0 1 1.5\n").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(matches!(e.kind, SwcErrorKind::BadValue { column: 7, .. }));
    }

    #[test]
    fn duplicate_ids_are_refused() {
        let e = parse("1 1 0 0 0 5 -1\n1 3 1 0 0 1 1\n").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(matches!(
            e.kind,
            SwcErrorKind::DuplicateId {
                id: 1,
                first_line: 1
            }
        ));
    }

    #[test]
    fn empty_file_is_refused() {
        assert_eq!(parse("# nothing\n").unwrap_err().kind, SwcErrorKind::Empty);
    }
}
