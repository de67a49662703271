//! The annotated fluorescent volume (docs/physics.md §4): per voxel a dye index
//! (0 = none), a concentration c (µM) and a label id, stored sparsely in bricks of 8³
//! voxels. Empty bricks take no memory beyond one index entry; an occupied voxel takes
//! 8 bytes (f32 concentration + u32 holding the dye in its top 8 bits and the label in the
//! low 24). A grid of a specimen whose objects carry their own media (docs/physics.md §23)
//! also holds a medium index per voxel (one byte beside each voxel; 0 = the background's):
//! a grid without them holds none.

/// Voxels along each edge of a brick.
pub const BRICK: usize = 8;
const SHIFT: usize = 3;
const MASK: usize = BRICK - 1;
const BRICK_VOXELS: usize = BRICK * BRICK * BRICK;
const ABSENT: u32 = u32::MAX;

/// One voxel's contents.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Voxel {
    /// 1-based index into the scene's dye table; 0 = no dye.
    pub dye: u8,
    /// Concentration, µM.
    pub concentration: f32,
    /// Ground-truth label id (< 2²⁴); 0 = none.
    pub label: u32,
}

/// Packs a dye index and label into one word.
#[inline]
pub fn pack_tag(dye: u8, label: u32) -> u32 {
    ((dye as u32) << 24) | (label & 0x00ff_ffff)
}

/// The sparse annotated grid.
#[derive(Clone, Debug)]
pub struct Grid {
    /// Voxels along x, y, z.
    pub dims: [usize; 3],
    /// Edge of a (cubic) voxel, µm.
    pub voxel_um: f64,
    /// Specimen position of the grid's corner with the smallest coordinates, µm.
    pub origin_um: [f64; 3],
    bdims: [usize; 3],
    bricks: Vec<u32>,
    conc: Vec<f32>,
    tag: Vec<u32>,
    /// With object media ([`Grid::with_media`]): each pool slot's medium index, 0 = the
    /// background's; empty otherwise.
    media: Vec<u8>,
    has_media: bool,
    /// Bytes the arrays may take, counting the moment a growing array is copied (old and new
    /// both held); `u64::MAX` for no bound.
    budget_bytes: u64,
    /// A brick was needed past the budget (or the allocator refused it): its writes were
    /// dropped, and the grid is incomplete.
    over_budget: bool,
}

/// Voxel index range [lo, hi) whose voxels intersect [p0, p1] along one axis of a lattice
/// whose first face is at `origin`, with spacing `voxel` and `n` voxels; (0, 0) when none does.
pub fn index_range(origin: f64, voxel: f64, n: usize, p0: f64, p1: f64) -> (usize, usize) {
    let t0 = ((p0 - origin) / voxel).floor().max(0.0);
    let t1 = ((p1 - origin) / voxel).ceil().min(n as f64);
    if t1 <= t0 || t1.is_nan() {
        return (0, 0);
    }
    (t0 as usize, t1 as usize)
}

impl Grid {
    /// Voxel index range [lo, hi) whose voxels intersect [p0, p1] along axis k.
    pub fn index_range(&self, k: usize, p0: f64, p1: f64) -> (usize, usize) {
        index_range(self.origin_um[k], self.voxel_um, self.dims[k], p0, p1)
    }

    /// An empty grid.
    pub fn new(dims: [usize; 3], voxel_um: f64, origin_um: [f64; 3]) -> Self {
        let bdims = [
            dims[0].div_ceil(BRICK),
            dims[1].div_ceil(BRICK),
            dims[2].div_ceil(BRICK),
        ];
        Self {
            dims,
            voxel_um,
            origin_um,
            bdims,
            bricks: vec![ABSENT; bdims[0] * bdims[1] * bdims[2]],
            conc: Vec::new(),
            tag: Vec::new(),
            media: Vec::new(),
            has_media: false,
            budget_bytes: u64::MAX,
            over_budget: false,
        }
    }

    /// The grid may take at most `bytes` (see [`Grid::over_budget`]).
    pub fn with_budget(mut self, bytes: u64) -> Self {
        self.budget_bytes = bytes;
        self
    }

    /// Whether a brick was refused for the budget (or by the allocator): the grid lacks
    /// voxels that were set, and must not be rendered.
    pub fn over_budget(&self) -> bool {
        self.over_budget
    }

    /// The grid holds a medium index per voxel (before any voxel is set).
    pub fn with_media(mut self) -> Self {
        self.has_media = self.conc.is_empty();
        self
    }

    /// Whether the grid holds medium indices (some object carries its own medium).
    #[inline]
    pub fn has_media(&self) -> bool {
        self.has_media
    }

    /// Bytes one voxel of a present brick takes.
    fn voxel_bytes(&self) -> u64 {
        8 + self.has_media as u64
    }

    /// The budget given by [`Grid::with_budget`].
    pub fn budget_bytes(&self) -> u64 {
        self.budget_bytes
    }

    /// Room for one more brick in `conc` and `tag`: capacity grows geometrically while the
    /// budget allows (the copy holds old and new arrays at once), then by what is left;
    /// false where not even one brick fits or the allocator refuses.
    fn reserve_brick(&mut self) -> bool {
        let len = self.conc.len();
        if len + BRICK_VOXELS <= self.conc.capacity() {
            return true;
        }
        let table = self.bricks.len() as u64 * 4;
        let old = self.conc.capacity() as u64;
        // 8 bytes a voxel (conc + tag), 9 with media; growing holds old + new
        let room = self.budget_bytes.saturating_sub(table) / self.voxel_bytes();
        let wanted = (2 * old).max((BRICK_VOXELS * 8) as u64);
        let new_cap = wanted.min(room.saturating_sub(old));
        if new_cap < (len + BRICK_VOXELS) as u64 {
            return false;
        }
        let extra = new_cap as usize - len;
        self.conc.try_reserve_exact(extra).is_ok()
            && self.tag.try_reserve_exact(extra).is_ok()
            && (!self.has_media || self.media.try_reserve_exact(extra).is_ok())
    }

    /// The block's far corner, µm.
    pub fn max_um(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| self.origin_um[k] + self.dims[k] as f64 * self.voxel_um)
    }

    /// Bricks along x, y, z.
    pub fn brick_dims(&self) -> [usize; 3] {
        self.bdims
    }

    #[inline]
    fn brick_of(&self, ix: usize, iy: usize, iz: usize) -> usize {
        ((iz >> SHIFT) * self.bdims[1] + (iy >> SHIFT)) * self.bdims[0] + (ix >> SHIFT)
    }

    /// Position of voxel (ix, iy, iz) inside its brick, 0..512.
    #[inline]
    pub fn offset_in_brick(ix: usize, iy: usize, iz: usize) -> usize {
        ((iz & MASK) << (2 * SHIFT)) | ((iy & MASK) << SHIFT) | (ix & MASK)
    }

    /// Pool slot of a voxel, if its brick is present.
    #[inline]
    pub fn slot(&self, ix: usize, iy: usize, iz: usize) -> Option<usize> {
        let b = self.bricks[self.brick_of(ix, iy, iz)];
        (b != ABSENT).then(|| b as usize * BRICK_VOXELS + Self::offset_in_brick(ix, iy, iz))
    }

    /// Raw (tag, concentration) of a voxel; (0, 0) when empty. Hot path of the integrator.
    #[inline]
    pub fn raw(&self, ix: usize, iy: usize, iz: usize) -> (u32, f32) {
        match self.slot(ix, iy, iz) {
            Some(s) => (self.tag[s], self.conc[s]),
            None => (0, 0.0),
        }
    }

    /// Pool slot base of the brick holding voxel (ix, iy, iz), if present.
    #[inline]
    pub fn brick_base(&self, ix: usize, iy: usize, iz: usize) -> Option<usize> {
        let b = self.bricks[self.brick_of(ix, iy, iz)];
        (b != ABSENT).then_some(b as usize * BRICK_VOXELS)
    }

    /// The medium index of a pool slot (0 = the background's; always 0 without media).
    #[inline]
    pub fn medium_at(&self, slot: usize) -> u8 {
        self.media.get(slot).copied().unwrap_or(0)
    }

    /// The medium index of voxel (ix, iy, iz): 0 (the background's) where its brick is
    /// absent or the grid holds no media.
    #[inline]
    pub fn medium(&self, ix: usize, iy: usize, iz: usize) -> u8 {
        self.slot(ix, iy, iz).map_or(0, |s| self.medium_at(s))
    }

    /// Raw (tag, concentration) of voxel (ix, iy, iz) in the brick whose slot base is `base`.
    #[inline]
    pub fn raw_in(&self, base: usize, ix: usize, iy: usize, iz: usize) -> (u32, f32) {
        let s = base + Self::offset_in_brick(ix, iy, iz);
        (self.tag[s], self.conc[s])
    }

    /// Raw (tag, concentration) at a pool slot (from [`Grid::brick_base`] + offset).
    #[inline]
    pub fn raw_at(&self, slot: usize) -> (u32, f32) {
        (self.tag[slot], self.conc[slot])
    }

    /// Multiplies the concentration at each pool slot by its factor (an exposure's
    /// survival, docs/physics.md eq. (70)).
    pub fn scale_slots(&mut self, factors: &[(usize, f64)]) {
        for &(slot, f) in factors {
            if let Some(c) = self.conc.get_mut(slot) {
                *c = (*c as f64 * f) as f32;
            }
        }
    }

    /// A voxel's contents.
    pub fn get(&self, ix: usize, iy: usize, iz: usize) -> Voxel {
        let (t, c) = self.raw(ix, iy, iz);
        Voxel {
            dye: (t >> 24) as u8,
            concentration: c,
            label: t & 0x00ff_ffff,
        }
    }

    /// Whether the brick (bx, by, bz) holds any voxel.
    #[inline]
    pub fn brick_present(&self, bx: usize, by: usize, bz: usize) -> bool {
        self.bricks[(bz * self.bdims[1] + by) * self.bdims[0] + bx] != ABSENT
    }

    /// The pool slot of voxel (ix, iy, iz), its brick allocated when absent; `None` past
    /// the budget.
    fn slot_or_alloc(&mut self, ix: usize, iy: usize, iz: usize) -> Option<usize> {
        let bi = self.brick_of(ix, iy, iz);
        if self.bricks[bi] == ABSENT {
            if self.over_budget {
                return None;
            }
            if !self.reserve_brick() {
                self.over_budget = true;
                return None;
            }
            self.bricks[bi] = (self.conc.len() / BRICK_VOXELS) as u32;
            self.conc.resize(self.conc.len() + BRICK_VOXELS, 0.0);
            self.tag.resize(self.tag.len() + BRICK_VOXELS, 0);
            if self.has_media {
                self.media.resize(self.media.len() + BRICK_VOXELS, 0);
            }
        }
        Some(self.bricks[bi] as usize * BRICK_VOXELS + Self::offset_in_brick(ix, iy, iz))
    }

    /// Sets a voxel, allocating its brick when needed.
    pub fn set(&mut self, ix: usize, iy: usize, iz: usize, v: Voxel) {
        if v.dye == 0 && v.label == 0 && self.slot(ix, iy, iz).is_none() {
            return;
        }
        if let Some(s) = self.slot_or_alloc(ix, iy, iz) {
            self.conc[s] = v.concentration;
            self.tag[s] = pack_tag(v.dye, v.label);
        }
    }

    /// Sets a voxel's medium index (docs/physics.md §23), allocating its brick when needed;
    /// ignored on a grid without media ([`Grid::with_media`]) and for index 0 where the
    /// brick is absent.
    pub fn set_medium(&mut self, ix: usize, iy: usize, iz: usize, medium: u8) {
        if !self.has_media || medium == 0 && self.slot(ix, iy, iz).is_none() {
            return;
        }
        if let Some(s) = self.slot_or_alloc(ix, iy, iz) {
            self.media[s] = medium;
        }
    }

    /// Voxel index containing a specimen point, if inside the block.
    pub fn voxel_of(&self, p: [f64; 3]) -> Option<[usize; 3]> {
        let mut out = [0usize; 3];
        for k in 0..3 {
            let t = (p[k] - self.origin_um[k]) / self.voxel_um;
            if !(t >= 0.0 && t < self.dims[k] as f64) {
                return None;
            }
            out[k] = t as usize;
        }
        Some(out)
    }

    /// Centre of voxel (ix, iy, iz), µm.
    pub fn voxel_center(&self, i: [usize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| self.origin_um[k] + (i[k] as f64 + 0.5) * self.voxel_um)
    }

    /// Number of present bricks.
    pub fn bricks_present(&self) -> usize {
        self.conc.len() / BRICK_VOXELS
    }

    /// Whether any voxel holds a dye at a concentration above zero.
    pub fn holds_dye(&self) -> bool {
        self.conc
            .iter()
            .zip(&self.tag)
            .any(|(&c, &t)| t >> 24 != 0 && c > 0.0)
    }

    /// Bytes held by the grid's arrays.
    pub fn memory_bytes(&self) -> usize {
        self.bricks.len() * 4 + self.conc.len() * 4 + self.tag.len() * 4 + self.media.len()
    }

    /// Bytes the grid's arrays have allocated (their capacity).
    pub fn allocated_bytes(&self) -> u64 {
        (self.bricks.capacity() * 4
            + self.conc.capacity() * 4
            + self.tag.capacity() * 4
            + self.media.capacity()) as u64
    }

    /// Bytes the brick table of a grid of `dims` takes (allocated before any voxel is set).
    pub fn table_bytes(dims: [usize; 3]) -> u64 {
        dims.iter()
            .map(|&d| d.div_ceil(BRICK) as u64)
            .product::<u64>()
            * 4
    }

    /// Bytes one present brick takes.
    pub const BRICK_BYTES: u64 = (BRICK_VOXELS * 8) as u64;

    /// Bytes one present brick takes in a grid with media ([`Grid::with_media`]).
    pub const BRICK_BYTES_WITH_MEDIA: u64 = (BRICK_VOXELS * 9) as u64;

    /// Calls `f(ix, iy, iz, tag, concentration)` for every voxel with a dye, brick by brick.
    pub fn for_each_occupied(&self, mut f: impl FnMut(usize, usize, usize, u32, f32)) {
        let [bx_n, by_n, bz_n] = self.bdims;
        for bz in 0..bz_n {
            for by in 0..by_n {
                for bx in 0..bx_n {
                    let b = self.bricks[(bz * by_n + by) * bx_n + bx];
                    if b == ABSENT {
                        continue;
                    }
                    let base = b as usize * BRICK_VOXELS;
                    for o in 0..BRICK_VOXELS {
                        let t = self.tag[base + o];
                        if t >> 24 == 0 {
                            continue;
                        }
                        let (ix, iy, iz) = (
                            bx * BRICK + (o & MASK),
                            by * BRICK + ((o >> SHIFT) & MASK),
                            bz * BRICK + (o >> (2 * SHIFT)),
                        );
                        if ix < self.dims[0] && iy < self.dims[1] && iz < self.dims[2] {
                            f(ix, iy, iz, t, self.conc[base + o]);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_never_allocates_past_its_budget_and_says_when_it_refused_a_brick() {
        let dims = [64, 64, 64];
        let budget = Grid::table_bytes(dims) + 20 * Grid::BRICK_BYTES;
        let mut g = Grid::new(dims, 1.0, [0.0; 3]).with_budget(budget);
        let v = Voxel {
            dye: 1,
            concentration: 1.0,
            label: 1,
        };
        // 10 bricks fit (their growth included); 64 do not
        for b in 0..10 {
            g.set(b * BRICK, 0, 0, v);
        }
        assert!(!g.over_budget());
        assert_eq!(g.bricks_present(), 10);
        for b in 0..64 {
            g.set((b % 8) * BRICK, (b / 8) * BRICK, 8, v);
        }
        assert!(g.over_budget());
        assert!(
            g.allocated_bytes() <= budget,
            "{} > {budget}",
            g.allocated_bytes()
        );
    }

    #[test]
    fn set_and_get_round_trip_and_empty_bricks_cost_nothing() {
        let mut g = Grid::new([20, 17, 9], 0.5, [0.0; 3]);
        assert_eq!(g.bricks_present(), 0);
        let v = Voxel {
            dye: 3,
            concentration: 2.5,
            label: 0x00ab_cdef,
        };
        g.set(19, 16, 8, v);
        assert_eq!(g.get(19, 16, 8), v);
        assert_eq!(g.get(0, 0, 0), Voxel::default());
        assert_eq!(g.bricks_present(), 1);
        // an occupied voxel costs 8 bytes in its brick
        assert_eq!(
            g.memory_bytes(),
            g.brick_dims().iter().product::<usize>() * 4 + 512 * 8
        );
        let mut seen = Vec::new();
        g.for_each_occupied(|x, y, z, t, c| seen.push((x, y, z, t >> 24, c)));
        assert_eq!(seen, vec![(19, 16, 8, 3, 2.5)]);
    }

    #[test]
    fn points_map_to_voxels_inside_the_block_only() {
        let g = Grid::new([4, 4, 4], 0.5, [-1.0, -1.0, -1.0]);
        assert_eq!(g.voxel_of([-1.0, -0.76, 0.99]), Some([0, 0, 3]));
        assert_eq!(g.voxel_of([1.0, 0.0, 0.0]), None);
        assert_eq!(g.voxel_center([0, 0, 0]), [-0.75, -0.75, -0.75]);
    }
}
