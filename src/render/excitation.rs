//! The excitation field of one section and channel: the sheet attenuated along its path
//! (docs/physics.md, eq. (16): E(p) · exp(−τ(p)), τ a prefix sum of μ_ext(λ_ex) along x per
//! voxel row, exact for piecewise-constant voxels), and the photons the section emits,
//! computed from the model voxel by voxel (docs/physics.md, eq. (18)).

use crate::physics::sheet::{Propagation, Sheet, SheetProfile};
use crate::physics::units;
use crate::scene::{Channel, Scene};
use crate::specimen::grid::BRICK;
use crate::specimen::Grid;
use rayon::prelude::*;

/// Attenuation of the sheet over the voxels it can reach in one section, stored for the
/// occupied bricks only (memory and time follow the occupied voxels, not the block's size).
#[derive(Clone, Debug)]
pub struct Excitation {
    pub sheet: Sheet,
    /// Sheet position z_s, µm.
    pub z_s: f64,
    /// N_ph, photons over the exposure.
    pub photons: f64,
    /// Half-extent in z of the sheet's support used for integration, µm.
    pub half_support: f64,
    /// Voxel ranges [lo, hi) along z and y where the sheet is non-zero.
    pub iz: (usize, usize),
    pub iy: (usize, usize),
    /// The voxels the sheet reaches, with everything the integrator reads.
    pub field: Field,
    /// σ_d(λ_ex) of each scene dye, µm².
    pub sigma_ex: Vec<f64>,
    /// Photons emitted (into 4π) by each dye over the section's exposure.
    pub emitted_per_dye: Vec<f64>,
    /// Largest photons absorbed per molecule over the exposure (E · σ), for the saturation check.
    pub max_absorbed_per_molecule: f64,
    /// Largest μ_ext(λ_ex) of the field's cells, µm⁻¹.
    pub max_mu_ex: f64,
}

const NONE: u32 = u32::MAX;
/// Voxels per brick.
pub const CELLS: usize = BRICK * BRICK * BRICK;

/// One voxel of the sheet's field: 16 bytes, one aligned load for the integrator, which
/// then needs neither the grid's arrays nor its brick table inside the sheet.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(16))]
pub struct SheetCell {
    /// exp(−τ) at the face where the sheet enters the voxel.
    pub att: f32,
    /// μ_ext(λ_ex) of the voxel (dyes + medium), µm⁻¹.
    pub mu_ex: f32,
    /// Dye concentration, µM (0 where the voxel holds no dye).
    pub conc: f32,
    /// Scene dye index + 1; 0 for no dye.
    pub dye: u32,
}

/// The sheet's field over the bricks it reaches: a table over the bricks of the slab
/// (every brick column along x, the brick rows of the sheet's y band and z support) that
/// points at an index of each occupied brick, which points at the cells of its dye voxels
/// only. A voxel without dye reads as the empty cell (no dye: the walk takes only the
/// medium's μ there), so a sparse specimen's field takes memory by its dye voxels, not by
/// its bricks.
#[derive(Clone, Debug)]
pub struct SheetField {
    /// Brick coordinates of the table's first brick, and the table's size in bricks.
    b0: [usize; 3],
    bn: [usize; 3],
    /// Index in `bricks` of each table entry, or NONE.
    table: Vec<u32>,
    bricks: Vec<BrickCells>,
    cells: Vec<SheetCell>,
}

/// Which voxels of a field brick hold dye, and where their cells are: the cell of in-brick
/// offset o (if bit o of `mask` is set) is at base + rank[o / 64] + the set bits of
/// mask[o / 64] below bit o % 64.
#[derive(Clone, Copy, Debug, Default)]
struct BrickCells {
    mask: [u64; CELLS / 64],
    rank: [u16; CELLS / 64],
    base: u32,
}

impl BrickCells {
    /// The dye voxels of the grid's brick at pool slot base `grid_base` (ranks from 0).
    fn of(g: &Grid, grid_base: usize) -> Self {
        let mut b = Self::default();
        for o in 0..CELLS {
            if g.raw_at(grid_base + o).0 >> 24 != 0 {
                b.mask[o / 64] |= 1 << (o % 64);
            }
        }
        let mut r = 0u16;
        for (rank, m) in b.rank.iter_mut().zip(&b.mask) {
            *rank = r;
            r += m.count_ones() as u16;
        }
        b
    }

    /// Cells the brick stores.
    fn count(&self) -> usize {
        self.rank[CELLS / 64 - 1] as usize + self.mask[CELLS / 64 - 1].count_ones() as usize
    }

    /// Index of offset `o`'s cell among the brick's (from 0), if it has one.
    #[inline(always)]
    fn rank_of(&self, o: usize) -> Option<usize> {
        let (w, bit) = ((o >> 6) & (CELLS / 64 - 1), o & 63);
        let m = self.mask[w];
        ((m >> bit) & 1 != 0)
            .then(|| self.rank[w] as usize + (m & ((1u64 << bit) - 1)).count_ones() as usize)
    }
}

/// One brick of a [`SheetField`], for reading its cells.
#[derive(Clone, Copy)]
pub struct FieldBrick<'f> {
    index: &'f BrickCells,
    cells: &'f [SheetCell],
}

impl FieldBrick<'_> {
    /// The cell at in-brick offset `o` ([`Grid::offset_in_brick`]); the empty cell where
    /// the voxel holds no dye.
    #[inline(always)]
    pub fn cell(&self, o: usize) -> SheetCell {
        self.index
            .rank_of(o)
            .and_then(|r| self.cells.get(self.index.base as usize + r))
            .copied()
            .unwrap_or_default()
    }
}

impl SheetField {
    /// Where brick (bx, by, bz) stands in the table, if inside it.
    #[inline]
    fn entry(&self, bx: usize, by: usize, bz: usize) -> Option<usize> {
        let (ry, rz) = (by.wrapping_sub(self.b0[1]), bz.wrapping_sub(self.b0[2]));
        (bx < self.bn[0] && ry < self.bn[1] && rz < self.bn[2])
            .then(|| (rz * self.bn[1] + ry) * self.bn[0] + bx)
    }

    /// The brick holding voxel (ix, iy, iz), if the sheet reaches it and it is occupied.
    #[inline]
    pub fn brick(&self, ix: usize, iy: usize, iz: usize) -> Option<FieldBrick<'_>> {
        let f = self.table[self.entry(ix / BRICK, iy / BRICK, iz / BRICK)?];
        let index = self.bricks.get(f as usize)?;
        Some(FieldBrick {
            index,
            cells: &self.cells,
        })
    }

    /// The cell of voxel (ix, iy, iz), if its brick is in the field.
    pub fn cell(&self, ix: usize, iy: usize, iz: usize) -> Option<SheetCell> {
        self.brick(ix, iy, iz)
            .map(|b| b.cell(Grid::offset_in_brick(ix, iy, iz)))
    }

    /// Bricks stored.
    pub fn bricks(&self) -> usize {
        self.bricks.len()
    }

    /// Bytes the table, the bricks' indices and the cells take.
    pub fn memory_bytes(&self) -> usize {
        self.table.len() * 4
            + self.bricks.len() * std::mem::size_of::<BrickCells>()
            + self.cells.len() * std::mem::size_of::<SheetCell>()
    }
}

/// The bricks of the slab (see [`SheetField`]), counted before anything is built.
struct BrickBuild {
    rows: Vec<(usize, usize)>,
    field: SheetField,
    /// Index of each row's first brick in the field's bricks (and their count, last).
    row_first: Vec<usize>,
    /// Each field brick's slot base in the grid's pool.
    grid_base: Vec<usize>,
}

impl BrickBuild {
    /// The table: the slab's occupied bricks, brick row by brick row (fixed brick y and z).
    fn plan(g: &Grid, iz: (usize, usize), iy: (usize, usize)) -> Self {
        let [nbx, _, _] = g.brick_dims();
        let rows: Vec<(usize, usize)> = if iz.0 < iz.1 && iy.0 < iy.1 {
            let (bz0, bz1) = (iz.0 / BRICK, (iz.1 - 1) / BRICK + 1);
            let (by0, by1) = (iy.0 / BRICK, (iy.1 - 1) / BRICK + 1);
            (bz0..bz1)
                .flat_map(|bz| (by0..by1).map(move |by| (by, bz)))
                .collect()
        } else {
            Vec::new()
        };
        let (b0, bn) = match (rows.first(), rows.last()) {
            (Some(&(by0, bz0)), Some(&(by1, bz1))) => {
                ([0, by0, bz0], [nbx, by1 + 1 - by0, bz1 + 1 - bz0])
            }
            _ => ([0; 3], [0; 3]),
        };
        let mut field = SheetField {
            b0,
            bn,
            table: vec![NONE; bn[0] * bn[1] * bn[2]],
            bricks: Vec::new(),
            cells: Vec::new(),
        };
        let mut row_first = Vec::with_capacity(rows.len() + 1);
        let mut grid_base = Vec::new();
        for &(by, bz) in &rows {
            row_first.push(grid_base.len());
            for bx in 0..nbx {
                if let Some(base) = g.brick_base(bx * BRICK, by * BRICK, bz * BRICK) {
                    if let Some(e) = field.entry(bx, by, bz) {
                        field.table[e] = grid_base.len() as u32;
                        grid_base.push(base);
                    }
                }
            }
        }
        row_first.push(grid_base.len());
        Self {
            rows,
            field,
            row_first,
            grid_base,
        }
    }

    /// Voxels of the occupied bricks (the slab's cells are weighed against these).
    fn slots(&self) -> usize {
        self.grid_base.len() * CELLS
    }

    /// Finds each brick's dye voxels (in parallel), places their cells in one allocation,
    /// then each brick row (8 × 8 voxel rows along x) fills its own part of it in parallel;
    /// the sums come back in row order, so they do not depend on the thread count.
    fn build(self, b: &RowBuild<'_>) -> (SheetField, Vec<RowSums>) {
        let Self {
            rows,
            mut field,
            row_first,
            grid_base,
        } = self;
        let g = b.g;
        let mut bricks: Vec<BrickCells> = grid_base
            .par_iter()
            .map(|&base| BrickCells::of(g, base))
            .collect();
        let mut next = 0usize;
        for brick in &mut bricks {
            brick.base = next as u32;
            next += brick.count();
        }
        let row_start: Vec<usize> = row_first
            .iter()
            .map(|&i| bricks.get(i).map_or(next, |b| b.base as usize))
            .collect();
        let mut cells = vec![SheetCell::default(); next];
        let mut parts: Vec<&mut [SheetCell]> = Vec::with_capacity(rows.len());
        let mut rest = cells.as_mut_slice();
        for w in row_start.windows(2) {
            let (part, tail) = rest.split_at_mut(w[1] - w[0]);
            parts.push(part);
            rest = tail;
        }
        let table = &field;
        let bricks_ref = &bricks;
        let sums: Vec<RowSums> = parts
            .into_par_iter()
            .zip(rows.par_iter().zip(&row_start))
            .map(|(part, (&(by, bz), &first))| {
                let mut out = b.sums();
                let bases = b.bases(by * BRICK, bz * BRICK);
                // each present brick's index, and where its cells start in this row's part
                let here: Vec<Option<(&BrickCells, usize)>> = (0..bases.len())
                    .map(|bx| {
                        bases[bx]?;
                        let c = bricks_ref.get(table.table[table.entry(bx, by, bz)?] as usize)?;
                        Some((c, c.base as usize - first))
                    })
                    .collect();
                for jz in bz * BRICK..((bz + 1) * BRICK).min(g.dims[2]) {
                    for jy in by * BRICK..((by + 1) * BRICK).min(g.dims[1]) {
                        b.fill_row(jy, jz, &bases, &mut out, |jx, cell| {
                            if let Some((c, st)) = here[jx / BRICK] {
                                // (every voxel `put` gets holds dye, so it has its cell)
                                if let Some(r) = c.rank_of(Grid::offset_in_brick(jx, jy, jz)) {
                                    part[st + r] = cell;
                                }
                            }
                        });
                    }
                }
                out
            })
            .collect();
        field.bricks = bricks;
        field.cells = cells;
        (field, sums)
    }
}

/// The sheet's field as one dense array over the slab's voxels (every x, the y band, the z
/// support), padded by one voxel of empty cells on every side: the layer walk's neighbours
/// are ±1 and ±row and ±plane away, and a step that rounding takes one voxel too far still
/// reads an empty cell.
#[derive(Clone, Debug)]
pub struct SheetSlab {
    /// Grid voxel index of cell 0 on each axis (the padding: one below the slab).
    first: [i64; 3],
    n: [usize; 3],
    cells: Vec<SheetCell>,
}

impl SheetSlab {
    /// Cells a slab over voxel ranges `iz`, `iy` (and every x) takes.
    fn cells_for(g: &Grid, iz: (usize, usize), iy: (usize, usize)) -> usize {
        if iz.0 < iz.1 && iy.0 < iy.1 {
            (g.dims[0] + 2) * (iy.1 - iy.0 + 2) * (iz.1 - iz.0 + 2)
        } else {
            0
        }
    }

    /// Each voxel row fills its own row of cells in parallel; the sums come back in row
    /// order, so they do not depend on the thread count. Voxels of absent bricks and voxels
    /// without dye keep the empty cell (no dye: the walk takes only the medium's μ there).
    fn build(b: &RowBuild<'_>, iz: (usize, usize), iy: (usize, usize)) -> (Self, Vec<RowSums>) {
        if Self::cells_for(b.g, iz, iy) == 0 {
            let empty = Self {
                first: [0; 3],
                n: [0; 3],
                cells: Vec::new(),
            };
            return (empty, Vec::new());
        }
        let n = [b.g.dims[0] + 2, iy.1 - iy.0 + 2, iz.1 - iz.0 + 2];
        let mut cells = vec![SheetCell::default(); n[0] * n[1] * n[2]];
        let sums: Vec<RowSums> = cells
            .par_chunks_mut(n[0])
            .enumerate()
            .filter_map(|(r, row)| {
                let (pz, py) = (r / n[1], r % n[1]);
                if pz == 0 || pz == n[2] - 1 || py == 0 || py == n[1] - 1 {
                    return None;
                }
                let (jy, jz) = (iy.0 + py - 1, iz.0 + pz - 1);
                let mut out = b.sums();
                b.fill_row(jy, jz, &b.bases(jy, jz), &mut out, |jx, cell| {
                    row[jx + 1] = cell
                });
                Some(out)
            })
            .collect();
        let first = [-1, iy.0 as i64 - 1, iz.0 as i64 - 1];
        (Self { first, n, cells }, sums)
    }

    /// Index steps of +1 voxel along x, y and z.
    #[inline]
    pub fn strides(&self) -> [i64; 3] {
        [1, self.n[0] as i64, (self.n[0] * self.n[1]) as i64]
    }

    /// Index of voxel `i` (grid indices; meaningful inside the slab and its padding).
    #[inline]
    pub fn index(&self, i: [i64; 3]) -> i64 {
        let [sx, sy, sz] = self.strides();
        (i[0] - self.first[0]) * sx + (i[1] - self.first[1]) * sy + (i[2] - self.first[2]) * sz
    }

    /// The cells, for [`SheetSlab::cell_at`] (a slice in a local stays in registers).
    #[inline]
    pub fn cells(&self) -> &[SheetCell] {
        &self.cells
    }

    /// The cell at `index` of `cells`, or the empty cell outside the array (a negative
    /// index wraps to far outside it).
    #[inline(always)]
    pub fn cell_at(cells: &[SheetCell], index: i64) -> SheetCell {
        match cells.get(index as usize) {
            Some(c) => *c,
            None => SheetCell::default(),
        }
    }

    /// The cell at `index`, or the empty cell outside the array.
    #[inline]
    pub fn at(&self, index: i64) -> SheetCell {
        Self::cell_at(&self.cells, index)
    }
}

/// The sheet's field in one of its two layouts.
#[derive(Clone, Debug)]
pub enum Field {
    Bricks(SheetField),
    Slab(SheetSlab),
}

impl Field {
    /// The cell of voxel (ix, iy, iz), if the field stores it (the slab's padding and an
    /// absent brick's voxels read as empty cells or nothing).
    pub fn cell(&self, ix: usize, iy: usize, iz: usize) -> Option<SheetCell> {
        match self {
            Field::Bricks(f) => f.cell(ix, iy, iz),
            Field::Slab(s) => {
                let i = [ix as i64, iy as i64, iz as i64];
                let inside =
                    (0..3).all(|k| i[k] > s.first[k] && i[k] < s.first[k] + s.n[k] as i64 - 1);
                inside.then(|| s.at(s.index(i)))
            }
        }
    }

    /// Bytes the field's cells and brick table take.
    pub fn memory_bytes(&self) -> usize {
        match self {
            Field::Bricks(f) => f.memory_bytes(),
            Field::Slab(s) => s.cells.len() * std::mem::size_of::<SheetCell>(),
        }
    }

    pub fn layout(&self) -> Layout {
        match self {
            Field::Bricks(_) => Layout::Bricks,
            Field::Slab(_) => Layout::Slab,
        }
    }
}

/// φ₁(x) = (eˣ − 1)/x, exact to double precision (series near 0).
#[inline]
pub fn phi1(x: f64) -> f64 {
    if x.abs() < SERIES_MAX {
        1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0)))
    } else {
        x.exp_m1() / x
    }
}

/// eˣ, with the series near 0 (no libm call for optically thin voxels).
#[inline]
pub fn exp_small(x: f64) -> f64 {
    if x.abs() < SERIES_MAX {
        1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0)))
    } else {
        x.exp()
    }
}

/// Below this |x|, [`exp_small`] and [`phi1`] use their series, whose first omitted term
/// (x⁴/24, x⁴/120) is under 5 × 10⁻¹⁸: exact in double precision.
pub const SERIES_MAX: f64 = 1e-4;

/// eˣ to second order, for the walks whose every exponent is below [`SERIES_MAX`]: the
/// relative error, under x³/6 < 1.7 × 10⁻¹³, is far below the f32 precision (6 × 10⁻⁸) at
/// which the attenuation and the image are stored.
#[inline(always)]
pub fn exp_thin(x: f64) -> f64 {
    1.0 + x * (1.0 + x * 0.5)
}

/// φ₁(x) to second order, for |x| < [`SERIES_MAX`] (relative error under x³/24).
#[inline(always)]
pub fn phi1_thin(x: f64) -> f64 {
    1.0 + x * (0.5 + x * (1.0 / 6.0))
}

/// What one part of the field's build (a brick row, or a voxel row) produced, besides its
/// cells.
struct RowSums {
    emitted: Vec<f64>,
    max_abs: f64,
    max_mu: f64,
}

/// Largest sin²θ_max for which the integrator may walk the sheet layer by layer (at most
/// one x face and one y face per z layer needs |ω_x|, |ω_y| ≤ |ω_z|, i.e. θ ≤ 45°; 0.49
/// leaves a margin for rounding).
pub const LAYER_SIN2_MAX: f64 = 0.49;

/// Which layout to store the field in: chosen by [`Excitation::compute`], or forced (tests
/// compare the two walks on the same rays).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    Bricks,
    Slab,
}

/// Everything the build of one voxel row along x needs.
struct RowBuild<'a> {
    g: &'a Grid,
    sheet: &'a Sheet,
    sigma_ex: &'a [f64],
    phi: &'a [f64],
    mu_m: f64,
    n_ph: f64,
    z_s: f64,
    iz: (usize, usize),
    band: (f64, f64),
}

impl RowBuild<'_> {
    /// Fills voxel row (jy, jz): walks it brick by brick in the sheet's direction of travel,
    /// accumulating τ voxel by voxel (an absent brick adds the medium's μ over its length),
    /// hands every dye voxel to `put` (x index, cell; the others keep the empty cell, with
    /// which the walk takes only the medium's μ), and adds each dye
    /// voxel's emission ∫_voxel E σ N φ dV to `out` (docs/physics.md, eqs. (16) and
    /// (18)). `bases` holds the grid's pool base of each brick along x.
    fn fill_row(
        &self,
        jy: usize,
        jz: usize,
        bases: &[Option<usize>],
        out: &mut RowSums,
        mut put: impl FnMut(usize, SheetCell),
    ) {
        let (g, sheet) = (self.g, self.sheet);
        let (v, lo, nx) = (g.voxel_um, g.origin_um, g.dims[0]);
        let nbx = bases.len();
        let (z0, z1) = (lo[2] + jz as f64 * v, lo[2] + (jz + 1) as f64 * v);
        let (y0, y1) = (lo[1] + jy as f64 * v, lo[1] + (jy + 1) as f64 * v);
        let oy = if (self.iz.0..self.iz.1).contains(&jz) {
            (y1.min(self.band.1) - y0.max(self.band.0)).max(0.0)
        } else {
            0.0
        };
        let mut tau = 0.0f64;
        for step in 0..nbx {
            let bx = match sheet.propagation {
                Propagation::PlusX => step,
                Propagation::MinusX => nbx - 1 - step,
            };
            let x_lo = bx * BRICK;
            let x_hi = (x_lo + BRICK).min(nx);
            let Some(base) = bases[bx] else {
                tau += self.mu_m * (x_hi - x_lo) as f64 * v;
                continue;
            };
            for k in 0..(x_hi - x_lo) {
                let jx = match sheet.propagation {
                    Propagation::PlusX => x_lo + k,
                    Propagation::MinusX => x_hi - 1 - k,
                };
                let (tag, c) = g.raw_in(base, jx, jy, jz);
                let dye = (tag >> 24) as usize;
                if dye == 0 {
                    // the empty cell: the walk takes only the medium's μ there
                    out.max_mu = out.max_mu.max(self.mu_m as f32 as f64);
                    tau += self.mu_m * v;
                    continue;
                }
                let n = units::number_density(c as f64);
                let m = self.sigma_ex[dye - 1] * n + self.mu_m;
                let a = (-tau).exp();
                out.max_mu = out.max_mu.max(m as f32 as f64);
                put(
                    jx,
                    SheetCell {
                        att: a as f32,
                        mu_ex: m as f32,
                        conc: c,
                        dye: dye as u32,
                    },
                );
                if oy > 0.0 {
                    let xc = lo[0] + (jx as f64 + 0.5) * v;
                    // ∫_voxel E dV = N_ph · overlap_y · ∫ profile dz / H · ∫ exp(−τ) dx
                    // (the beam radius w(x) taken at the voxel centre)
                    let ez = sheet.z_integral_per_photon(xc, z0, z1, self.z_s);
                    let e_dv = self.n_ph * oy * ez * a * v * phi1(-m * v);
                    out.emitted[dye - 1] += self.sigma_ex[dye - 1] * n * self.phi[dye - 1] * e_dv;
                    let zc = self.z_s.clamp(z0, z1);
                    let peak = self.n_ph
                        * sheet.irradiance_per_photon(xc, sheet.center_y_um, zc, self.z_s)
                        * a;
                    out.max_abs = out.max_abs.max(peak * self.sigma_ex[dye - 1]);
                }
                tau += m * v;
            }
        }
    }

    /// The grid's pool base of each brick along x in the brick row holding (jy, jz).
    fn bases(&self, jy: usize, jz: usize) -> Vec<Option<usize>> {
        (0..self.g.brick_dims()[0])
            .map(|bx| self.g.brick_base(bx * BRICK, jy, jz))
            .collect()
    }

    fn sums(&self) -> RowSums {
        RowSums {
            emitted: vec![0.0; self.sigma_ex.len()],
            max_abs: 0.0,
            max_mu: 0.0,
        }
    }
}

impl Excitation {
    /// Total photons emitted in the section over the exposure.
    pub fn emitted_total(&self) -> f64 {
        // fold from +0.0: an empty float sum is −0.0
        self.emitted_per_dye.iter().fold(0.0, |a, b| a + b)
    }

    /// Computes the field of the section at z_s for `channel`: for every voxel row along x
    /// inside the sheet's support, τ accumulates voxel by voxel in the direction of travel,
    /// and each dye voxel's emission ∫_voxel E σ N φ dV is summed exactly (docs/physics.md,
    /// eqs. (16) and (18)). The layout is the dense slab where the
    /// integrator can walk it layer by layer (θ_max ≤ 45°) and it takes at most twice the
    /// cells of the occupied bricks; the bricks otherwise.
    pub fn compute(scene: &Scene, channel: &Channel, z_s: f64) -> Self {
        Self::compute_with(scene, channel, z_s, None)
    }

    /// [`Excitation::compute`] with the layout forced when `layout` is given.
    pub fn compute_with(
        scene: &Scene,
        channel: &Channel,
        z_s: f64,
        layout: Option<Layout>,
    ) -> Self {
        let g = &scene.grid;
        let sheet = scene.sheet_for(channel);
        let lo = g.origin_um;
        let hi = g.max_um();
        let half_support = sheet.max_half_support(lo[0], hi[0]);
        let iz = g.index_range(2, z_s - half_support, z_s + half_support);
        let band = (
            sheet.center_y_um - sheet.height_um / 2.0,
            sheet.center_y_um + sheet.height_um / 2.0,
        );
        let iy = g.index_range(1, band.0, band.1);
        let sigma_ex: Vec<f64> = scene
            .dyes
            .iter()
            .map(|d| d.sigma(channel.lambda_ex_nm))
            .collect();
        let phi: Vec<f64> = scene.dyes.iter().map(|d| d.phi).collect();
        let build = RowBuild {
            g,
            sheet: &sheet,
            sigma_ex: &sigma_ex,
            phi: &phi,
            mu_m: scene.medium.mu_ext_at(channel.lambda_ex_nm),
            n_ph: channel.photons,
            z_s,
            iz,
            band,
        };
        let bricks = BrickBuild::plan(g, iz, iy);
        let slab_cells = SheetSlab::cells_for(g, iz, iy);
        let layout = layout.unwrap_or(
            if scene.objective.sin2_theta_max() <= LAYER_SIN2_MAX
                && slab_cells <= 2 * bricks.slots()
            {
                Layout::Slab
            } else {
                Layout::Bricks
            },
        );
        let (field, rows) = match layout {
            Layout::Bricks => {
                let (f, rows) = bricks.build(&build);
                (Field::Bricks(f), rows)
            }
            Layout::Slab => {
                let (s, rows) = SheetSlab::build(&build, iz, iy);
                (Field::Slab(s), rows)
            }
        };
        let nd = sigma_ex.len();
        let mut emitted_per_dye = vec![0.0; nd];
        let mut max_absorbed_per_molecule: f64 = 0.0;
        let mut max_mu_ex: f64 = 0.0;
        for r in rows {
            max_mu_ex = max_mu_ex.max(r.max_mu);
            for (d, e) in r.emitted.iter().enumerate() {
                emitted_per_dye[d] += e;
            }
            max_absorbed_per_molecule = max_absorbed_per_molecule.max(r.max_abs);
        }
        Self {
            sheet,
            z_s,
            photons: channel.photons,
            half_support,
            iz,
            iy,
            field,
            sigma_ex,
            emitted_per_dye,
            max_absorbed_per_molecule,
            max_mu_ex,
        }
    }

    /// Uniform slab irradiance inside the slab, photons/µm² (N_ph / (H T)).
    pub fn uniform_irradiance(&self) -> Option<f64> {
        match self.sheet.profile {
            SheetProfile::Uniform { thickness_um } => {
                Some(self.photons / (self.sheet.height_um * thickness_um))
            }
            SheetProfile::Gaussian { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn cube(from: &str, size: f64) -> crate::scene::Scene {
        crate::scene::from_test_json(&json!({
            "version": 1,
            "specimen": { "voxel_size_um": 0.5, "size_um": [size, 20, 20],
                          "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [10, 10, 10],
                                        "dye": "EGFP", "concentration_uM": 5000 }] },
            "sheet": { "thickness_um": 4, "from": from },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        }))
    }

    #[test]
    fn sheet_attenuates_along_its_direction_of_travel_and_either_side_emits_the_same() {
        let (a, b) = (cube("-x", 20.0), cube("+x", 20.0));
        let ea = Excitation::compute(&a, &a.channels[0], 0.0);
        let eb = Excitation::compute(&b, &b.channels[0], 0.0);
        assert!((ea.emitted_total() / eb.emitted_total() - 1.0).abs() < 1e-9);
        // exp(−τ) at the entry face of the cube's first and last voxels along x, mid-row
        let g = &a.grid;
        let att = |e: &Excitation, ix: usize| {
            assert!(g.brick_base(ix, 20, 20).is_some());
            e.field.cell(ix, 20, 20).unwrap().att
        };
        assert!(att(&ea, 29) < att(&ea, 10) && att(&eb, 10) < att(&eb, 29));
        // the emitted total is the absorbed fraction of the photons reaching the cube:
        // E · L² · (1 − e^{−σNL}) · φ per unit height, σN from the dye (docs/physics.md,
        // check C1)
        let d = &a.dyes[0];
        let mu = d.sigma(488.0) * crate::physics::units::number_density(5000.0);
        let expect = 1e12 / (20.0 * 4.0) * 10.0 * 4.0 * (1.0 - (-mu * 10.0).exp()) * d.phi;
        assert!(
            (ea.emitted_total() / expect - 1.0).abs() < 1e-6,
            "{} {}",
            ea.emitted_total(),
            expect
        );
    }

    #[test]
    fn an_empty_block_stores_no_field() {
        let p = cube("-x", 400.0);
        let e = Excitation::compute(&p, &p.channels[0], 0.0);
        // only the bricks of the cube inside the slab (a 4 µm slab over a 10 µm cube): the
        // dense slab would take far more than twice their cells, so the bricks are chosen
        let Field::Bricks(f) = &e.field else {
            panic!("a mostly empty slab is stored as bricks");
        };
        assert!(f.bricks() <= 3 * 3 * 2, "{}", f.bricks());
        // a block the cube mostly fills is stored as the dense slab (θ_max = 22° here): at
        // z_s = 2 µm the slab's 8 voxel layers span two brick layers of 3 × 3 occupied
        // bricks (9 216 cells), the padded slab takes 26 × 42 × 10 = 10 920
        let p = cube("-x", 12.0);
        let e = Excitation::compute(&p, &p.channels[0], 2.0);
        assert_eq!(e.field.layout(), Layout::Slab);
    }

    #[test]
    fn both_layouts_hold_the_same_cells() {
        let p = cube("+x", 20.0);
        let ch = &p.channels[0];
        let b = Excitation::compute_with(&p, ch, 0.3, Some(Layout::Bricks));
        let s = Excitation::compute_with(&p, ch, 0.3, Some(Layout::Slab));
        let g = &p.grid;
        let mut seen = 0;
        for iz in s.iz.0..s.iz.1 {
            for iy in s.iy.0..s.iy.1 {
                for ix in 0..g.dims[0] {
                    let cs = s.field.cell(ix, iy, iz).unwrap_or_default();
                    match b.field.cell(ix, iy, iz) {
                        Some(cb) => {
                            assert_eq!(cs, cb, "({ix}, {iy}, {iz})");
                            seen += (cb.dye > 0) as usize;
                        }
                        // an absent brick: the slab holds an empty cell
                        None => assert_eq!(cs.dye, 0),
                    }
                }
            }
        }
        assert!(seen > 1000, "{seen}");
        assert!((b.emitted_total() / s.emitted_total() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_bricked_field_stores_a_cell_per_dye_voxel_only() {
        // sub-voxel beads: most voxels of their bricks hold no dye
        let p = crate::scene::from_test_json(&json!({
            "version": 1,
            "specimen": { "voxel_size_um": 0.5, "size_um": [40, 20, 20],
                          "objects": [{ "type": "beads", "count": 300, "radius_um": 0.2,
                                        "dye": "EGFP", "concentration_uM": 50, "seed": 3 }] },
            "sheet": { "profile": "gaussian", "thickness_um": 3 },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        }));
        let ch = &p.channels[0];
        let b = Excitation::compute_with(&p, ch, 0.0, Some(Layout::Bricks));
        let s = Excitation::compute_with(&p, ch, 0.0, Some(Layout::Slab));
        let g = &p.grid;
        let (mut dye_voxels, mut empty_in_bricks) = (0usize, 0usize);
        for iz in s.iz.0..s.iz.1 {
            for iy in s.iy.0..s.iy.1 {
                for ix in 0..g.dims[0] {
                    let cs = s.field.cell(ix, iy, iz).unwrap_or_default();
                    let cb = b.field.cell(ix, iy, iz);
                    assert_eq!(cs, cb.unwrap_or_default(), "({ix}, {iy}, {iz})");
                    dye_voxels += (cs.dye > 0) as usize;
                    empty_in_bricks += (cb.is_some_and(|c| c.dye == 0)) as usize;
                }
            }
        }
        let Field::Bricks(f) = &b.field else {
            panic!("forced layout")
        };
        assert!(dye_voxels > 100, "{dye_voxels}");
        assert!(empty_in_bricks > 10 * dye_voxels, "{empty_in_bricks}");
        // a cell for each dye voxel of the bricks stored (over their whole z range), and
        // for no other voxel
        let mut in_bricks = 0;
        for iz in 0..g.dims[2] {
            for iy in 0..g.dims[1] {
                for ix in 0..g.dims[0] {
                    if let Some(c) = b.field.cell(ix, iy, iz) {
                        let dye = g.get(ix, iy, iz).dye as u32;
                        assert_eq!(c.dye, dye, "({ix}, {iy}, {iz})");
                        in_bricks += (dye > 0) as usize;
                    }
                }
            }
        }
        assert!(in_bricks >= dye_voxels);
        let stored: usize = f.bricks.iter().map(BrickCells::count).sum();
        assert_eq!((stored, f.cells.len()), (in_bricks, in_bricks));
    }
}
