//! Synthetic neurons grown from the seed, in the SWC frame (+y towards the pia): a spherical
//! soma, four to seven basal dendritic trees branching twice, an apical dendrite with
//! oblique branches and a tuft, and a descending axon with collaterals. Branches are
//! persistent random walks of 3 µm steps whose radius tapers linearly. The sizes follow
//! layer 2/3–5 pyramidal cells of rodent cortex in broad strokes (basal reach ≈ the arbor
//! radius, apical trunk ≈ 1.6 × that, dendrite radii 1–2 µm at the soma to 0.3 µm at the
//! tips); they are meant to give cortex-like density and texture, not anatomy.
//! Every number comes from a counter-based hash of (seed, neuron, draw), so a neuron does
//! not depend on how many others are generated or on threads.

use super::swc::{kind, Morphology, Point, Soma};
use crate::rng::{hash_key, to_unit};

/// Shape parameters of the generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeuronParams {
    pub soma_radius_um: f64,
    pub arbor_radius_um: f64,
    pub axon_length_um: f64,
}

struct Draws {
    key: u64,
    n: u64,
}

impl Draws {
    fn u(&mut self) -> f64 {
        self.n += 1;
        to_unit(hash_key(&[self.key, self.n]))
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.u()
    }
    /// A direction uniform on the unit sphere.
    fn dir(&mut self) -> [f64; 3] {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).max(0.0).sqrt();
        [s * phi.cos(), z, s * phi.sin()]
    }
}

fn norm(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-12);
    v.map(|x| x / l)
}

const STEP_UM: f64 = 3.0;

struct Builder<'a> {
    pts: Vec<Point>,
    rng: &'a mut Draws,
}

impl Builder<'_> {
    fn push(&mut self, kind: u8, pos: [f64; 3], radius: f64, parent: usize) -> usize {
        self.pts.push(Point {
            kind,
            pos,
            radius,
            parent: Some(parent),
        });
        self.pts.len() - 1
    }

    /// A persistent random walk of `length` from the point `parent` along `dir`, radius
    /// tapering from `r0` to `r1`; returns the indices of its points and the final heading.
    #[allow(clippy::too_many_arguments)]
    fn walk(
        &mut self,
        parent: usize,
        mut dir: [f64; 3],
        length: f64,
        r0: f64,
        r1: f64,
        kind: u8,
        wiggle: f64,
    ) -> (Vec<usize>, [f64; 3]) {
        let steps = (length / STEP_UM).ceil().max(1.0) as usize;
        let mut at = parent;
        let mut path = Vec::with_capacity(steps);
        for s in 1..=steps {
            let j = self.rng.dir();
            dir = norm([0, 1, 2].map(|k| dir[k] + wiggle * j[k]));
            let p = self.pts[at].pos;
            let pos = [0, 1, 2].map(|k| p[k] + dir[k] * length / steps as f64);
            let r = r0 + (r1 - r0) * s as f64 / steps as f64;
            at = self.push(kind, pos, r, at);
            path.push(at);
        }
        (path, dir)
    }

    /// A branch that splits in two `depth` more times, each child 0.85 × as long.
    #[allow(clippy::too_many_arguments)]
    fn tree(
        &mut self,
        parent: usize,
        dir: [f64; 3],
        length: f64,
        r0: f64,
        r_tip: f64,
        kind: u8,
        depth: u32,
    ) {
        let r_end = if depth == 0 {
            r_tip
        } else {
            r_tip + (r0 - r_tip) * 0.55
        };
        let (path, end_dir) = self.walk(parent, dir, length, r0, r_end, kind, 0.25);
        let Some(&last) = path.last() else { return };
        if depth == 0 {
            return;
        }
        for side in [-1.0, 1.0] {
            // turn by 20–45° about a random axis perpendicular to the heading
            let j = self.rng.dir();
            let ang = self.rng.range(20f64, 45.0).to_radians() * side;
            let perp = norm([
                j[1] * end_dir[2] - j[2] * end_dir[1],
                j[2] * end_dir[0] - j[0] * end_dir[2],
                j[0] * end_dir[1] - j[1] * end_dir[0],
            ]);
            let d = norm([0, 1, 2].map(|k| end_dir[k] * ang.cos() + perp[k] * ang.sin().abs()));
            let len = length * self.rng.range(0.75, 0.95);
            self.tree(last, d, len, r_end, r_tip, kind, depth - 1);
        }
    }
}

/// Grows neuron `index` of the population `seed`, soma at the origin.
pub fn generate(seed: u64, index: u64, p: &NeuronParams) -> Morphology {
    let mut rng = Draws {
        key: hash_key(&[0x6e65_7572, seed, index]),
        n: 0,
    };
    let rs = p.soma_radius_um * rng.range(0.8, 1.2);
    let a = p.arbor_radius_um;
    let mut b = Builder {
        pts: vec![Point {
            kind: kind::SOMA,
            pos: [0.0; 3],
            radius: rs,
            parent: None,
        }],
        rng: &mut rng,
    };
    // basal trees: directions away from the apical pole
    let n_basal = 4 + (b.rng.u() * 4.0) as usize;
    for _ in 0..n_basal {
        let mut d = b.rng.dir();
        d[1] = d[1].min(0.3) - 0.2;
        let d = norm(d);
        let start = b.push(kind::BASAL, d.map(|x| x * rs), 1.0, 0);
        let len = a * b.rng.range(0.3, 0.45);
        b.tree(start, d, len, 1.0, 0.3, kind::BASAL, 2);
    }
    // apical trunk, obliques and tuft
    let up = norm([b.rng.range(-0.1, 0.1), 1.0, b.rng.range(-0.1, 0.1)]);
    let start = b.push(kind::APICAL, up.map(|x| x * rs), 2.0, 0);
    let trunk_len = a * b.rng.range(1.3, 1.9);
    let (trunk, top_dir) = b.walk(start, up, trunk_len, 2.0, 0.8, kind::APICAL, 0.08);
    let n_oblique = 3 + (b.rng.u() * 3.0) as usize;
    for _ in 0..n_oblique {
        let at = trunk[(b.rng.range(0.15, 0.7) * trunk.len() as f64) as usize];
        let mut d = b.rng.dir();
        d[1] = d[1].abs() * 0.5;
        let len = a * b.rng.range(0.3, 0.5);
        b.tree(at, norm(d), len, 0.7, 0.3, kind::APICAL, 0);
    }
    if let Some(&top) = trunk.last() {
        let len = a * b.rng.range(0.25, 0.35);
        b.tree(top, top_dir, len, 0.8, 0.3, kind::APICAL, 2);
    }
    // axon downwards, with collaterals
    if p.axon_length_um > 0.0 {
        let down = norm([b.rng.range(-0.15, 0.15), -1.0, b.rng.range(-0.15, 0.15)]);
        let start = b.push(kind::AXON, down.map(|x| x * rs), 0.5, 0);
        let (axon, _) = b.walk(start, down, p.axon_length_um, 0.5, 0.3, kind::AXON, 0.1);
        let n_coll = 2 + (b.rng.u() * 3.0) as usize;
        for _ in 0..n_coll {
            let at = axon[(b.rng.range(0.2, 0.9) * axon.len() as f64) as usize];
            let mut d = b.rng.dir();
            d[1] *= 0.3;
            let len = p.axon_length_um * b.rng.range(0.3, 0.6);
            let (_, _) = b.walk(at, norm(d), len, 0.3, 0.25, kind::AXON, 0.2);
        }
    }
    let pts = b.pts;
    Morphology {
        soma: Soma::Sphere {
            center: [0.0; 3],
            radius: rs,
        },
        points: pts,
        zero_radius_lines: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: NeuronParams = NeuronParams {
        soma_radius_um: 6.0,
        arbor_radius_um: 120.0,
        axon_length_um: 250.0,
    };

    #[test]
    fn same_seed_same_neuron_and_parents_come_first() {
        let a = generate(5, 17, &P);
        assert_eq!(a, generate(5, 17, &P));
        assert_ne!(a, generate(5, 18, &P));
        for (k, p) in a.points.iter().enumerate() {
            assert!(p.parent.is_none_or(|q| q < k));
            assert!(p.radius > 0.0);
        }
        let kinds: Vec<u8> = a.points.iter().map(|p| p.kind).collect();
        for k in [kind::SOMA, kind::AXON, kind::BASAL, kind::APICAL] {
            assert!(kinds.contains(&k));
        }
    }

    #[test]
    fn total_length_is_cortex_like() {
        let m = generate(1, 0, &P);
        let len: f64 = m
            .points
            .iter()
            .filter_map(|p| {
                p.parent.map(|q| {
                    let a = m.points[q].pos;
                    ((p.pos[0] - a[0]).powi(2)
                        + (p.pos[1] - a[1]).powi(2)
                        + (p.pos[2] - a[2]).powi(2))
                    .sqrt()
                })
            })
            .sum();
        // a few millimetres of dendrite and local axon per cell
        assert!((1000.0..6000.0).contains(&len), "{len}");
    }
}
