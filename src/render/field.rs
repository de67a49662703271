//! The sheet's field (docs/physics.md §5, §10): one 16-byte [`SheetCell`] per voxel the
//! sheet reaches — attenuation at its entry face, μ_ex, concentration, dye — in one of two
//! layouts, chosen per section and channel by `Excitation::compute`:
//!
//! - [`SheetSlab`], one dense array over the slab (every x, the sheet's y band and z
//!   support) padded by a voxel of empty cells, walked z layer by z layer;
//! - [`SheetField`], the slab's occupied bricks behind a slab-local brick table, each brick
//!   storing cells for its dye voxels only, found by a 512-bit mask and per-word ranks,
//!   walked by the DDA.
//!
//! A layout places the cells; what goes in them (τ, and each voxel's emission) is the
//! excitation's [`RowFill`].

use crate::specimen::grid::BRICK;
use crate::specimen::Grid;
use rayon::prelude::*;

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
    /// Scene dye index + 1 (0 for no dye), plus the voxel's medium index times the scene's
    /// dyes + 1 (`excitation::cell_index`; docs/physics.md §23).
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
            // a dye, or an object's medium (docs/physics.md §23)
            if g.raw_at(grid_base + o).0 >> 24 != 0 || g.medium_at(grid_base + o) != 0 {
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
pub struct BrickBuild {
    rows: Vec<(usize, usize)>,
    field: SheetField,
    /// Index of each row's first brick in the field's bricks (and their count, last).
    row_first: Vec<usize>,
    /// Each field brick's slot base in the grid's pool.
    grid_base: Vec<usize>,
}

impl BrickBuild {
    /// The table: the slab's occupied bricks, brick row by brick row (fixed brick y and z).
    pub fn plan(g: &Grid, iz: (usize, usize), iy: (usize, usize)) -> Self {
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
    pub fn slots(&self) -> usize {
        self.grid_base.len() * CELLS
    }

    /// Finds each brick's dye voxels (in parallel), places their cells in one allocation,
    /// then each brick row (8 × 8 voxel rows along x) fills its own part of it in parallel;
    /// the sums come back in row order, so they do not depend on the thread count.
    pub fn build<B: RowFill>(self, b: &B) -> (SheetField, Vec<B::Sums>) {
        let Self {
            rows,
            mut field,
            row_first,
            grid_base,
        } = self;
        let g = b.grid();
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
        let sums: Vec<B::Sums> = parts
            .into_par_iter()
            .zip(rows.par_iter().zip(&row_start))
            .map(|(part, (&(by, bz), &first))| {
                let mut out = b.sums();
                let bases = brick_bases(g, by * BRICK, bz * BRICK);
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
    pub fn cells_for(g: &Grid, iz: (usize, usize), iy: (usize, usize)) -> usize {
        if iz.0 < iz.1 && iy.0 < iy.1 {
            (g.dims[0] + 2) * (iy.1 - iy.0 + 2) * (iz.1 - iz.0 + 2)
        } else {
            0
        }
    }

    /// Each voxel row fills its own row of cells in parallel; the sums come back in row
    /// order, so they do not depend on the thread count. Voxels of absent bricks and voxels
    /// without dye keep the empty cell (no dye: the walk takes only the medium's μ there).
    pub fn build<B: RowFill>(
        b: &B,
        iz: (usize, usize),
        iy: (usize, usize),
    ) -> (Self, Vec<B::Sums>) {
        let g = b.grid();
        if Self::cells_for(g, iz, iy) == 0 {
            let empty = Self {
                first: [0; 3],
                n: [0; 3],
                cells: Vec::new(),
            };
            return (empty, Vec::new());
        }
        let n = [g.dims[0] + 2, iy.1 - iy.0 + 2, iz.1 - iz.0 + 2];
        let mut cells = vec![SheetCell::default(); n[0] * n[1] * n[2]];
        let sums: Vec<B::Sums> = cells
            .par_chunks_mut(n[0])
            .enumerate()
            .filter_map(|(r, row)| {
                let (pz, py) = (r / n[1], r % n[1]);
                if pz == 0 || pz == n[2] - 1 || py == 0 || py == n[1] - 1 {
                    return None;
                }
                let (jy, jz) = (iy.0 + py - 1, iz.0 + pz - 1);
                let mut out = b.sums();
                b.fill_row(jy, jz, &brick_bases(g, jy, jz), &mut out, |jx, cell| {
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

/// Largest sin²θ_max for which the integrator may walk the sheet layer by layer (at most
/// one x face and one y face per z layer needs |ω_x|, |ω_y| ≤ |ω_z|, i.e. θ ≤ 45°; 0.49
/// leaves a margin for rounding).
pub const LAYER_SIN2_MAX: f64 = 0.49;

/// Which layout to store the field in: chosen by `Excitation::compute`, or forced (tests
/// compare the two walks on the same rays).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    Bricks,
    Slab,
}

/// What fills the field's voxel rows along x: the excitation's build, of which a layout
/// only places the cells (and collects the parts' sums in row order).
pub trait RowFill: Sync {
    /// What one part of the build (a brick row, or a voxel row) produces besides its cells.
    type Sums: Send;
    /// The grid the field covers.
    fn grid(&self) -> &Grid;
    /// Empty sums for one part.
    fn sums(&self) -> Self::Sums;
    /// Fills voxel row (jy, jz): hands every dye voxel's cell to `put` (x index, cell; the
    /// other voxels keep the empty cell) and adds to `out`. `bases` holds the grid's pool
    /// base of each brick along x ([`brick_bases`]).
    fn fill_row(
        &self,
        jy: usize,
        jz: usize,
        bases: &[Option<usize>],
        out: &mut Self::Sums,
        put: impl FnMut(usize, SheetCell),
    );
}

/// The grid's pool base of each brick along x in the brick row holding (jy, jz).
pub fn brick_bases(g: &Grid, jy: usize, jz: usize) -> Vec<Option<usize>> {
    (0..g.brick_dims()[0])
        .map(|bx| g.brick_base(bx * BRICK, jy, jz))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::excitation::Excitation;
    use serde_json::json;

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
