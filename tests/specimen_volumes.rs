//! Voxelized volumes against the analytic ones: cylinder, tapered frustum, sphere (the neuron
//! primitives) and closed meshes (cube, torus), each within 2 % at 0.5 µm voxels, placed off
//! the lattice and tilted so no face lines up with the voxels by accident.

use lsfm::specimen::grid::Grid;
use lsfm::specimen::mesh::{self, TriMesh};
use lsfm::specimen::neuron::{self, Lattice, Placement, Prim};
use lsfm::specimen::shapes::Fill;
use std::f64::consts::PI;

const VOXEL: f64 = 0.5;

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1]).hypot(b[2] - a[2])
}

fn lattice() -> Lattice {
    Lattice {
        dims: [80, 80, 80],
        voxel: VOXEL,
        origin: [-20.0; 3],
    }
}

fn prim_volume(p: Prim) -> f64 {
    let lat = lattice();
    neuron::raster_volume(&lat, &neuron::rasterize(&lat, &[p], 7))
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    let rel = got / want - 1.0;
    println!(
        "{what}: {got:.3} µm³ vs analytic {want:.3} µm³ ({:+.3} %)",
        100.0 * rel
    );
    assert!(rel.abs() < tol, "{what}: {got} vs {want}");
}

#[test]
fn cylinder_volume_within_2_percent() {
    let (r, a, b) = (2.0, [-6.1, -3.3, -4.7], [5.2, 6.9, 3.4]);
    let l = dist(a, b);
    close(
        prim_volume(Prim::frustum(a, r, b, r)),
        PI * r * r * l,
        0.02,
        "cylinder",
    );
}

#[test]
fn thin_cylinders_below_the_voxel_size_keep_their_volume() {
    // dendrite-like fibres of radius 0.3 µm at 0.5 µm voxels: the covered fractions carry
    // them. Each boundary voxel's estimate is unbiased but noisy (27 samples): one 30 µm
    // fibre scatters by about 1.5 % (1σ), so eight fibres are summed (about 0.5 %).
    let r = 0.3;
    let (mut got, mut want) = (0.0, 0.0);
    for k in 0..8 {
        let o = k as f64 * 1.37 - 5.0;
        let (a, b) = ([-12.0, -7.3 + o, 1.1 - o], [13.5, 9.9 + o, -2.2 + 0.5 * o]);
        want += PI * r * r * dist(a, b);
        got += prim_volume(Prim::frustum(a, r, b, r));
    }
    close(got, want, 0.02, "eight thin cylinders");
}

#[test]
fn tapered_frustum_volume_within_2_percent() {
    let (r0, r1, a, b) = (4.0, 1.5, [-7.3, 2.1, -5.0], [6.6, -4.4, 6.2]);
    let h = dist(a, b);
    let want = PI * h * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0;
    close(
        prim_volume(Prim::frustum(a, r0, b, r1)),
        want,
        0.02,
        "frustum",
    );
}

#[test]
fn sphere_volume_within_2_percent() {
    close(
        prim_volume(Prim::sphere([0.13, -0.31, 0.27], 5.0)),
        4.0 / 3.0 * PI * 125.0,
        0.02,
        "sphere",
    );
}

fn grid_volume(g: &Grid, c: f64) -> f64 {
    let mut s = 0.0;
    g.for_each_occupied(|_, _, _, _, x| s += x as f64);
    s / c * g.voxel_um.powi(3)
}

const FILL: Fill = Fill {
    dye: 1,
    concentration: 2.0,
    label: 3,
    medium: 0,
};

fn voxelize(m: &TriMesh, place: Placement) -> f64 {
    let mut g = Grid::new([80, 80, 80], VOXEL, [-20.0; 3]);
    mesh::fill(&mut g, &m.placed(&place), FILL, 0).expect("closed mesh");
    grid_volume(&g, FILL.concentration)
}

/// Exact volume of a closed polyhedron: Σ a·(b×c) / 6 (divergence theorem).
fn polyhedron_volume(m: &TriMesh) -> f64 {
    m.tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.verts[i as usize]);
            (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]))
                / 6.0
        })
        .sum()
}

fn cube_obj(side: f64) -> String {
    let h = side / 2.0;
    let mut s = String::new();
    for z in [-h, h] {
        for y in [-h, h] {
            for x in [-h, h] {
                s += &format!("v {x} {y} {z}\n");
            }
        }
    }
    // vertex (x, y, z) bits → index 1 + x + 2y + 4z; faces wound outwards
    s += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    s
}

fn torus(big_r: f64, r: f64, nu: usize, nv: usize) -> TriMesh {
    let mut m = TriMesh::default();
    for i in 0..nu {
        let u = i as f64 / nu as f64 * 2.0 * PI;
        for j in 0..nv {
            let v = j as f64 / nv as f64 * 2.0 * PI;
            m.verts.push([
                (big_r + r * v.cos()) * u.cos(),
                (big_r + r * v.cos()) * u.sin(),
                r * v.sin(),
            ]);
        }
    }
    let id = |i: usize, j: usize| ((i % nu) * nv + (j % nv)) as u32;
    for i in 0..nu {
        for j in 0..nv {
            m.tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            m.tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    m
}

#[test]
fn closed_cube_mesh_volume_within_2_percent() {
    let m = mesh::parse("cube.obj", cube_obj(10.0).as_bytes()).unwrap();
    assert!(
        (polyhedron_volume(&m) - 1000.0).abs() < 1e-9,
        "faces wound outwards"
    );
    let place = Placement {
        position: [0.17, -0.29, 0.41],
        rotation: neuron::rotation_from_deg([20.0, 35.0, -10.0]),
        scale: 1.0,
    };
    close(voxelize(&m, place), 1000.0, 0.02, "cube mesh, tilted");
    close(
        voxelize(&m, Placement::at([0.1, 0.2, 0.3])),
        1000.0,
        0.02,
        "cube mesh, aligned",
    );
}

#[test]
fn closed_torus_mesh_volume_within_2_percent() {
    let m = torus(8.0, 3.0, 96, 48);
    let place = Placement {
        position: [0.21, 0.13, -0.37],
        rotation: neuron::rotation_from_deg([30.0, 0.0, 15.0]),
        scale: 1.0,
    };
    let got = voxelize(&m, place);
    close(
        got,
        2.0 * PI * PI * 8.0 * 9.0,
        0.02,
        "torus mesh vs the analytic torus",
    );
    close(
        got,
        polyhedron_volume(&m),
        0.02,
        "torus mesh vs its polyhedron",
    );
}

#[test]
fn inside_out_mesh_still_has_its_inside() {
    let mut m = torus(8.0, 3.0, 48, 24);
    for t in &mut m.tris {
        t.swap(1, 2);
    }
    let got = voxelize(&m, Placement::at([0.0; 3]));
    close(got, -polyhedron_volume(&m), 0.02, "inverted torus");
}

#[test]
fn small_hole_is_tolerated_and_an_open_surface_is_refused() {
    // drop two of the 4608 triangles: the winding number still knows the inside
    let mut m = torus(8.0, 3.0, 96, 24);
    let want = polyhedron_volume(&m);
    m.tris.drain(100..102);
    assert!(m.boundary_edges().0 > 0);
    close(
        voxelize(&m, Placement::at([0.0; 3])),
        want,
        0.02,
        "torus with a small hole",
    );
    // half a cube: no inside
    let cube = mesh::parse("cube.obj", cube_obj(10.0).as_bytes()).unwrap();
    let open = TriMesh {
        verts: cube.verts.clone(),
        tris: cube.tris[..6].to_vec(),
    };
    let mut g = Grid::new([80, 80, 80], VOXEL, [-20.0; 3]);
    let e = mesh::fill(&mut g, &open, FILL, 0).unwrap_err();
    assert!(e.to_string().contains("not closed enough"), "{e}");
}

#[test]
fn neuron_population_grid_does_not_depend_on_thread_count() {
    let text = r#"{ "voxel_size_um": 0.5, "size_um": [60, 60, 30], "objects": [
        { "type": "procedural_neurons", "count": 70, "labelled_fraction": 0.5,
          "dyes": ["EGFP", "mCherry"], "concentration_uM": 3, "arbor_radius_um": 25,
          "axon_length_um": 40, "soma_radius_um": 4, "label": 10 } ] }"#;
    let spec: lsfm::spec::SpecimenSpec = serde_json::from_str(text).unwrap();
    let dye = |n: &str| Some(if n == "EGFP" { 1 } else { 2 });
    let data = lsfm::files::DataDir::confined(".");
    let grid_with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (g, report) =
            pool.install(|| lsfm::specimen::build_specimen(&spec, 5, &dye, &data).unwrap());
        let mut cells = Vec::new();
        g.for_each_occupied(|x, y, z, t, c| cells.push((x, y, z, t, c.to_bits())));
        (cells, report.neurons.len())
    };
    let (one, n1) = grid_with(1);
    let (three, n3) = grid_with(3);
    assert!(n1 > 20 && !one.is_empty());
    assert_eq!(n1, n3);
    assert!(one == three, "same seed, same grid, whatever the threads");
}
