//! The Gibson–Lanni aberration of a refractive-index mismatch (docs/physics.md §21): the
//! optical path difference between the conditions an objective was designed for (its
//! immersion, coverslip and working distance, the emitter on the coverslip) and those of
//! the experiment (the immersion and coverslip in use, an emitter at depth d in a specimen
//! of index n_s), as a phase across the pupil in units of the immersion's wavenumber
//! k = 2π n_i / λ (eqs. (99)–(101)).

/// The indices (and thicknesses, µm) of design and experiment. Every index exceeds the NA
/// (checked at `objective.na`), so every ray of the cone is real in every medium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IndexMismatch {
    /// Numerical aperture: the sine invariant n sin θ of the marginal ray.
    pub na: f64,
    /// Specimen medium n_s, immersion in use n_i and designed for n_i*.
    pub n_specimen: f64,
    pub n_immersion: f64,
    pub n_immersion_design: f64,
    /// The design working distance t_i*.
    pub working_distance_um: f64,
    /// Coverslip in use (n_g, t_g) and designed for (n_g*, t_g*); thickness 0 for none.
    pub n_coverslip: f64,
    pub t_coverslip_um: f64,
    pub n_coverslip_design: f64,
    pub t_coverslip_design_um: f64,
}

impl IndexMismatch {
    /// Whether the experiment is the design, with the specimen index-matched to the
    /// immersion: then the phase is zero at every depth and the PSF is §16's.
    pub fn is_matched(&self) -> bool {
        self.n_specimen == self.n_immersion
            && self.n_immersion == self.n_immersion_design
            && (self.t_coverslip_um == self.t_coverslip_design_um
                && (self.t_coverslip_um == 0.0 || self.n_coverslip == self.n_coverslip_design))
    }

    /// sin α = NA / n_i: the largest immersion-side sine of the pupil.
    pub fn sin_alpha(&self) -> f64 {
        self.na / self.n_immersion
    }

    /// n cos θ_n of the ray with immersion-side sine s in a medium of index n
    /// (n sin θ_n = n_i s), and its derivative in s.
    #[inline]
    fn axial(&self, n: f64, s: f64) -> (f64, f64) {
        let ni_s = self.n_immersion * s;
        let q = (n * n - ni_s * ni_s).max(0.0).sqrt();
        let dq = if q > 0.0 {
            -self.n_immersion * ni_s / q
        } else {
            0.0
        };
        (q, dq)
    }

    /// D(s) of eq. (100), the phase per unit of k·d, and its derivative in s.
    pub fn depth_term(&self, s: f64) -> (f64, f64) {
        let (qs, dqs) = self.axial(self.n_specimen, s);
        let (qi, dqi) = self.axial(self.n_immersion, s);
        ((qs - qi) / self.n_immersion, (dqs - dqi) / self.n_immersion)
    }

    /// C(s) of eq. (101), µm: the depth-independent phase per unit of k (immersion and
    /// coverslip differing from the design), and its derivative in s.
    pub fn fixed_term(&self, s: f64) -> (f64, f64) {
        let (qi, dqi) = self.axial(self.n_immersion, s);
        let (qd, dqd) = self.axial(self.n_immersion_design, s);
        let (qg, dqg) = self.axial(self.n_coverslip, s);
        let (qgd, dqgd) = self.axial(self.n_coverslip_design, s);
        let (ti, tg, tgd) = (
            self.working_distance_um,
            self.t_coverslip_um,
            self.t_coverslip_design_um,
        );
        let n = self.n_immersion;
        (
            (ti * (qi - qd) + tg * qg - tgd * qgd) / n,
            (ti * (dqi - dqd) + tg * dqg - tgd * dqgd) / n,
        )
    }

    /// The spread (largest minus smallest value) of D and of C over the pupil, sampled at
    /// 257 sines: what the table's depth and wavenumber steps are chosen from.
    pub fn spreads(&self) -> (f64, f64) {
        let sa = self.sin_alpha();
        let (mut d, mut c) = (
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, f64::NEG_INFINITY),
        );
        for i in 0..=256 {
            let s = sa * i as f64 / 256.0;
            let (dv, _) = self.depth_term(s);
            let (cv, _) = self.fixed_term(s);
            d = (d.0.min(dv), d.1.max(dv));
            c = (c.0.min(cv), c.1.max(cv));
        }
        (d.1 - d.0, c.1 - c.0)
    }
}

/// The aberration phase of one table, Ψ(s) = c D(s) + κ C(s) with c = k d and κ = k
/// (eq. (102)), and its slope in s (the ray's lateral reach, in a = kρ).
#[derive(Clone, Copy, Debug)]
pub struct PupilPhase {
    pub mismatch: IndexMismatch,
    /// c = k d (dimensionless) and κ = k (µm⁻¹).
    pub depth: f64,
    pub k: f64,
}

impl PupilPhase {
    #[inline]
    pub fn at(&self, s: f64) -> (f64, f64) {
        let (d, dd) = self.mismatch.depth_term(s);
        let (c, dc) = self.mismatch.fixed_term(s);
        (self.depth * d + self.k * c, self.depth * dd + self.k * dc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn water_into_glycerol() -> IndexMismatch {
        IndexMismatch {
            na: 0.8,
            n_specimen: 1.45,
            n_immersion: 1.33,
            n_immersion_design: 1.33,
            working_distance_um: 150.0,
            n_coverslip: 1.52,
            t_coverslip_um: 0.0,
            n_coverslip_design: 1.52,
            t_coverslip_design_um: 0.0,
        }
    }

    /// The paraxial limit of eq. (100): D(s) ≈ (n_s − n_i)/n_i − s² n_i (1/n_s − 1/n_i)/2,
    /// and its slope by finite differences.
    #[test]
    fn depth_term_has_its_paraxial_limit_and_slope() {
        let m = water_into_glycerol();
        let (ns, ni) = (m.n_specimen, m.n_immersion);
        let s = 1e-3;
        let want = (ns - ni) / ni - 0.5 * s * s * (ni / ns - 1.0);
        assert!((m.depth_term(s).0 - want).abs() < 1e-12);
        for s in [0.1, 0.3, 0.55] {
            let h = 1e-6;
            let fd = (m.depth_term(s + h).0 - m.depth_term(s - h).0) / (2.0 * h);
            assert!((fd - m.depth_term(s).1).abs() < 1e-7, "{s}");
            let fd = (m.fixed_term(s + h).0 - m.fixed_term(s - h).0) / (2.0 * h);
            assert!((fd - m.fixed_term(s).1).abs() < 1e-6, "{s}");
        }
    }

    #[test]
    fn the_design_itself_is_matched_and_has_no_phase() {
        let mut m = water_into_glycerol();
        assert!(!m.is_matched());
        m.n_specimen = m.n_immersion;
        assert!(m.is_matched());
        assert_eq!(m.spreads(), (0.0, 0.0));
    }
}
