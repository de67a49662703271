//! The SWC reader (the NeuroMorpho.Org format): one point per line,
//! `id type x y z radius parent`, `#` comments, parent −1 for the root.
//!
//! The reader checks what the voxelizer relies on and names the line at fault: seven numeric
//! columns with integer id, type and parent; unique ids; every parent defined, and defined
//! before its children; no cycles; a single root; radii > 0 (or the [`RadiusRules`] given),
//! except on a soma of several points, which its points define. The soma is recognised in
//! the conventions found in the wild (see [`Soma`]). Errors never quote the file.

use thiserror::Error;

/// SWC structure identifiers (the standard's `type` column).
pub mod kind {
    pub const SOMA: u8 = 1;
    pub const AXON: u8 = 2;
    pub const BASAL: u8 = 3;
    pub const APICAL: u8 = 4;
}

/// What is wrong with an SWC file, with the 1-based line number. Like every file reader's
/// error ([`crate::files::ParseError`]) it says where and what was expected, never what the
/// line holds: ids and values are named by their line and field, not quoted.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("line {line}: {kind}")]
pub struct SwcError {
    pub line: usize,
    pub kind: SwcErrorKind,
}

/// The kinds of malformed SWC input.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SwcErrorKind {
    #[error("expected 7 fields (id type x y z radius parent), found {0}")]
    Columns(usize),
    #[error("field {column} ({name}): expected {expected}")]
    BadValue {
        column: usize,
        name: &'static str,
        expected: &'static str,
    },
    #[error("field 1 (id): the id is used twice (first on line {first_line})")]
    DuplicateId { first_line: usize },
    #[error("field 6 (radius): expected a radius > 0, found a negative one (for archived files with negative radii, \"negative_radii\": \"absolute\" reads |r|)")]
    NegativeRadius,
    #[error("field 6 (radius): expected a radius > 0, found 0 on a neurite point or a one-point soma (\"zero_radii\": \"min_voxel\" reads such a radius as half a voxel)")]
    ZeroRadius,
    #[error("field 7 (parent): the parent id is defined nowhere in the file")]
    MissingParent,
    #[error("field 7 (parent): the parent is defined later, on line {parent_line}: parents must come before their children")]
    ForwardParent { parent_line: usize },
    #[error("field 7 (parent): the point is its own ancestor (a cycle through lines {cycle})")]
    Cycle { cycle: String },
    #[error("field 7 (parent): a second root (parent -1); the first root is on line {first_line}")]
    SeveralRoots { first_line: usize },
    #[error("the file holds no points")]
    Empty,
}

/// How radii that are not positive are read (the job spec's `negative_radii` and
/// `zero_radii`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RadiusRules {
    /// Read a negative radius as its absolute value (else it is an error).
    pub abs_negative: bool,
    /// The radius, in the file's units, given to a point whose radius is 0 where the
    /// geometry needs one (a neurite point, a one-point soma); None: such a radius is an
    /// error. A soma outline or stack of soma points needs no radii (MorphIO writes 0).
    pub zero_as: Option<f64>,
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
    /// Lines of the points whose radius 0 was read as [`RadiusRules::zero_as`].
    pub zero_radius_lines: Vec<usize>,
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
        }));
    }
    let pos = [num(2)?, num(3)?, num(4)?];
    let mut radius = num(5)?;
    let parent = int(6)?;
    if abs_negative && radius < 0.0 {
        radius = -radius;
    }
    if radius < 0.0 {
        return Err(fail(SwcErrorKind::NegativeRadius));
    }
    if id < 0 {
        return Err(fail(SwcErrorKind::BadValue {
            column: 1,
            name: "id",
            expected: "a non-negative integer",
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

/// Parses SWC text with the default rules (radii must be positive, except on a soma outline
/// or stack). Every error names the line (1-based) it was found on.
pub fn parse(text: &str) -> Result<Morphology, SwcError> {
    parse_with(text, RadiusRules::default())
}

/// Parses SWC text; `rules` say how negative radii (some archived reconstructions store
/// radii with a stray sign) and zero radii off the soma's outline are read.
pub fn parse_with(text: &str, rules: RadiusRules) -> Result<Morphology, SwcError> {
    use std::collections::HashMap;
    let mut rows = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        rows.push(parse_row(i + 1, content, rules.abs_negative)?);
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
                        first_line: rows[f].line,
                    },
                });
            }
            first_root = index.get(&r.id).copied();
        } else if !index.contains_key(&r.parent) {
            return Err(SwcError {
                line: r.line,
                kind: SwcErrorKind::MissingParent,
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
                    .map(|&p| rows[p].line.to_string())
                    .collect();
                return Err(SwcError {
                    line: rows[k].line,
                    kind: SwcErrorKind::Cycle {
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
    let zero_radius_lines = zero_radii(&mut points, &rows, rules.zero_as)?;
    let soma = soma_of(&points);
    Ok(Morphology {
        points,
        soma,
        zero_radius_lines,
    })
}

/// Zero radii: a soma given by several points (an outline, or a stack) needs none, the points
/// define it (MorphIO writes its contour points with radius 0); anywhere else a zero radius
/// becomes `zero_as` (the lines so changed are returned), or is an error.
fn zero_radii(
    points: &mut [Point],
    rows: &[Row],
    zero_as: Option<f64>,
) -> Result<Vec<usize>, SwcError> {
    let soma_points = points.iter().filter(|p| p.kind == kind::SOMA).count();
    let mut lines = Vec::new();
    for (p, r) in points.iter_mut().zip(rows) {
        if p.radius > 0.0 || (p.kind == kind::SOMA && soma_points >= 2) {
            continue;
        }
        match zero_as {
            Some(z) => {
                p.radius = z;
                lines.push(r.line);
            }
            None => {
                return Err(SwcError {
                    line: r.line,
                    kind: SwcErrorKind::ZeroRadius,
                })
            }
        }
    }
    Ok(lines)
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
///   are), or soma points all of radius 0 (MorphIO's contour): a sphere at the outline's
///   centroid whose radius is the mean distance of the outline's points to it (NeuroM's
///   simple-contour soma), whatever the points' radii;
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
            // points without radii can only be an outline, closed in the file or not
            let outline = (0..n).all(|k| p(k).radius == 0.0);
            if closed || outline {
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
        assert!(e.to_string().contains("field 4 (y)"), "{e}");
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
            SwcErrorKind::DuplicateId { first_line: 1 }
        ));
    }

    #[test]
    fn empty_file_is_refused() {
        assert_eq!(parse("# nothing\n").unwrap_err().kind, SwcErrorKind::Empty);
    }
}
