//! Range checks of every field of a parsed job spec, in one place, before any rendering.

use super::*;
use crate::physics::photophysics;
use crate::physics::spectrum::{LAMBDA_MAX_NM, LAMBDA_MIN_NM};

/// Highest label id: labels share 32 bits with the dye index (24 + 8), and ImageJ shows
/// uint32 labels exactly only below 2²⁴ (docs/formats.md §4).
pub const MAX_LABEL: u32 = (1 << 24) - 1;

struct Checker {
    issues: Vec<SpecIssue>,
}

impl Checker {
    fn fail(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.issues.push(SpecIssue {
            path: path.into(),
            message: message.into(),
        });
    }
    fn positive(&mut self, path: &str, v: f64) -> bool {
        if !(v.is_finite() && v > 0.0) {
            self.fail(path, format!("must be > 0, got {v}"));
            return false;
        }
        true
    }
    /// Positive and at most `max`, a bound past which the physics is absurd and the
    /// arithmetic overflows (the bound and its reason go into the message).
    fn positive_at_most(&mut self, path: &str, v: f64, max: f64, unit: &str, why: &str) {
        if self.positive(path, v) && v > max {
            self.fail(path, format!("must be ≤ {max:e}{unit} ({why}), got {v:e}"));
        }
    }

    fn non_negative(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.fail(path, format!("must be ≥ 0, got {v}"));
        }
    }
    fn finite(&mut self, path: &str, v: f64) {
        if !v.is_finite() {
            self.fail(path, format!("must be a finite number, got {v}"));
        }
    }
    /// Whether `v` is within [lo, hi]; an issue at `path` where not.
    fn within(&mut self, path: &str, v: f64, lo: f64, hi: f64, unit: &str) -> bool {
        let ok = v.is_finite() && v >= lo && v <= hi;
        if !ok {
            self.fail(path, format!("must be within {lo}–{hi}{unit}, got {v}"));
        }
        ok
    }
    fn points(&mut self, path: &str, pts: &[[f64; 2]], max_value: Option<f64>) {
        if pts.len() < 2 {
            self.fail(
                path,
                format!(
                    "needs at least two [wavelength_nm, value] points, got {}",
                    pts.len()
                ),
            );
            return;
        }
        for (i, p) in pts.iter().enumerate() {
            if !p[0].is_finite() || (i > 0 && p[0] <= pts[i - 1][0]) {
                self.fail(
                    format!("{path}[{i}][0]"),
                    format!("wavelengths must increase, got {}", p[0]),
                );
                return;
            }
            let hi = max_value.unwrap_or(f64::INFINITY);
            if !(p[1].is_finite() && p[1] >= 0.0 && p[1] <= hi) {
                let range = max_value.map_or("≥ 0".to_string(), |m| format!("within 0–{m}"));
                self.fail(
                    format!("{path}[{i}][1]"),
                    format!("must be {range}, got {}", p[1]),
                );
                return;
            }
        }
        if !pts.iter().any(|p| p[1] > 0.0 && p[0] <= LAMBDA_MAX_NM)
            || pts[pts.len() - 1][0] < LAMBDA_MIN_NM
        {
            self.fail(path, "is zero everywhere on 350–800 nm".to_string());
        }
    }
    fn spectral(&mut self, path: &str, v: &SpectralValue) {
        match v {
            SpectralValue::Constant(c) => self.non_negative(path, *c),
            SpectralValue::Reduced(r) => {
                if !path.ends_with("scattering_per_um") {
                    self.fail(
                        path,
                        "takes a number or [[nm, value], ...]: the power law {a_per_um, b, ref_nm} is for scattering_per_um",
                    );
                    return;
                }
                self.non_negative(&format!("{path}.a_per_um"), r.a_per_um);
                self.within(&format!("{path}.b"), r.b, 0.0, 5.0, "");
                self.within(
                    &format!("{path}.ref_nm"),
                    r.ref_nm,
                    LAMBDA_MIN_NM,
                    LAMBDA_MAX_NM,
                    " nm",
                );
            }
            SpectralValue::Table(t) => {
                // the element at fault: the wavelength ([i][0]) or the value ([i][1])
                for (i, p) in t.iter().enumerate() {
                    let at = if !p[0].is_finite() || (i > 0 && p[0] <= t[i - 1][0]) {
                        0
                    } else if !(p[1].is_finite() && p[1] >= 0.0) {
                        1
                    } else {
                        continue;
                    };
                    self.fail(
                        format!("{path}[{i}][{at}]"),
                        format!("needs increasing wavelengths and values ≥ 0, got {p:?}"),
                    );
                    return;
                }
                if t.is_empty() {
                    self.fail(path, "needs at least one [wavelength_nm, value] point");
                }
            }
        }
    }
    fn file(&mut self, path: &str, f: &str) {
        if f.trim().is_empty() {
            self.fail(path, "must name a file, got an empty string");
        }
    }
    fn curve(&mut self, path: &str, c: &CurveSpec) {
        match c {
            CurveSpec::Ideal => {}
            CurveSpec::Tabulated(t) => self.points(&format!("{path}.tabulated"), t, Some(1.0)),
            CurveSpec::Csv(f) => self.file(&format!("{path}.csv"), f),
        }
    }
}

/// Checks every value of a parsed spec; returns all issues found (empty when valid), one
/// section after another in the order of the spec.
pub fn validate(spec: &JobSpec, limits: &Limits) -> Vec<SpecIssue> {
    let mut c = Checker { issues: Vec::new() };
    check_header(&mut c, spec);
    check_specimen(&mut c, &spec.specimen, limits);
    let dye_names = check_dyes(&mut c, &spec.dyes);
    let used_dyes = check_objects(&mut c, &spec.specimen.objects, &dye_names);
    check_sheet(&mut c, &spec.sheet, spec.specimen.medium.refractive_index);
    check_objective(&mut c, &spec.objective, limits);
    check_design(
        &mut c,
        &spec.objective,
        spec.specimen.medium.refractive_index,
    );
    check_camera(&mut c, spec);
    check_channels(&mut c, spec);
    let n_sections = check_stack(&mut c, &spec.stack, limits);
    check_order(&mut c, &spec.stack, n_sections);
    check_acquisition(&mut c, &spec.acquisition, &dye_names, &used_dyes);
    check_sampling(&mut c, &spec.sampling);
    check_scattering(&mut c, spec);
    check_boundaries(&mut c, spec);
    check_object_media(&mut c, spec);
    check_work(&mut c, spec, n_sections, limits);
    c.issues
}

/// `version` and `name`.
fn check_header(c: &mut Checker, spec: &JobSpec) {
    if spec.version != 1 {
        c.fail("version", format!("must be 1, got {}", spec.version));
    }
    if spec.name.trim().is_empty() {
        c.fail("name", "must not be empty");
    }
}

/// The block (voxel and block sizes, the voxel limit, origin) and its medium.
fn check_specimen(c: &mut Checker, sp: &SpecimenSpec, limits: &Limits) {
    let voxel_ok = c.positive("specimen.voxel_size_um", sp.voxel_size_um);
    let mut sizes_ok = true;
    for (i, s) in sp.size_um.iter().enumerate() {
        sizes_ok &= c.positive(&format!("specimen.size_um[{i}]"), *s);
    }
    if voxel_ok && sizes_ok {
        let n: f64 = sp
            .size_um
            .iter()
            .map(|s| (s / sp.voxel_size_um).ceil().max(1.0))
            .product();
        if n > limits.max_voxels as f64 {
            c.fail(
                "specimen",
                format!(
                    "size_um / voxel_size_um gives {n:.3e} voxels, over the limit of {} voxels",
                    limits.max_voxels
                ),
            );
        }
    }
    if let Some(o) = sp.origin_um {
        for (i, v) in o.iter().enumerate() {
            c.finite(&format!("specimen.origin_um[{i}]"), *v);
        }
    }
    c.within(
        "specimen.medium.refractive_index",
        sp.medium.refractive_index,
        1.0,
        3.0,
        "",
    );
    c.spectral(
        "specimen.medium.absorption_per_um",
        &sp.medium.absorption_per_um,
    );
    c.spectral(
        "specimen.medium.scattering_per_um",
        &sp.medium.scattering_per_um,
    );
    let g = sp.medium.anisotropy;
    if !(g.is_finite() && g > -1.0 && g < 1.0) {
        c.fail(
            "specimen.medium.anisotropy",
            format!("must be within (−1, 1), exclusive (a Henyey–Greenstein g), got {g}"),
        );
    }
}

/// Objects that may carry their own medium: the medium index of a voxel is one byte, 0 the
/// background's.
pub const MAX_OBJECT_MEDIA: usize = 255;

/// The objects' own media (docs/physics.md §23): on a type whose voxels can carry one (box,
/// sphere, layer; a bead is sub-voxel), each coefficient in the background's ranges, the
/// refractive index the background's (index boundaries are not modelled), at most
/// [`MAX_OBJECT_MEDIA`] of them (the multiple-scattering pass walks them too, their μ_s in
/// eq. (92)'s estimate in [`check_scattering`]).
fn check_object_media(c: &mut Checker, spec: &JobSpec) {
    let bg = &spec.specimen.medium;
    let mut count = 0usize;
    for (i, o) in spec.specimen.objects.iter().enumerate() {
        let Some(m) = o.medium() else { continue };
        let p = format!("specimen.objects[{i}].medium");
        if matches!(o, ObjectSpec::Beads { .. }) {
            c.fail(
                &p,
                "cannot be given to beads: a bead is smaller than a voxel and a voxel carries \
                 one medium; give the region a box or sphere with the medium instead",
            );
        } else if !m.is_background(bg) {
            count += 1;
            if count == MAX_OBJECT_MEDIA + 1 {
                c.fail(
                    &p,
                    format!(
                        "at most {MAX_OBJECT_MEDIA} objects may carry a medium other than the \
                         background's, got more from this one on"
                    ),
                );
            }
        }
        if let Some(a) = &m.absorption_per_um {
            c.spectral(&format!("{p}.absorption_per_um"), a);
        }
        if let Some(s) = &m.scattering_per_um {
            c.spectral(&format!("{p}.scattering_per_um"), s);
        }
        let g = m.anisotropy.unwrap_or(bg.anisotropy);
        if !(g.is_finite() && g > -1.0 && g < 1.0) {
            c.fail(
                format!("{p}.anisotropy"),
                format!("must be within (−1, 1), exclusive (a Henyey–Greenstein g), got {g}"),
            );
        }
        if let Some(n) = m.refractive_index {
            let path = format!("{p}.refractive_index");
            if c.within(&path, n, 1.0, 3.0, "") && n != bg.refractive_index {
                check_index_step(c, spec, &path, n);
            }
        }
    }
}

/// An object whose medium's index n differs from the background's refracts at the faces of
/// its voxels (docs/physics.md §24): the geometric camera and the straight, unpivoted
/// uniform or Gaussian sheet model that; a diffraction PSF (tabulated for one homogeneous
/// medium), a pivoted sweep and a Bessel sheet do not, and are refused with it.
fn check_index_step(c: &mut Checker, spec: &JobSpec, path: &str, n: f64) {
    let bg = spec.specimen.medium.refractive_index;
    let with = |what: &str| {
        format!(
            "differs from specimen.medium.refractive_index ({bg}), which refracts at the object's \
             voxel faces; that is not modelled with {what}, got {n}"
        )
    };
    if spec.objective.psf != PsfSpec::Geometric {
        c.fail(
            path,
            with("a diffraction PSF (objective.psf must be \"geometric\")"),
        );
    }
    if spec.sheet.pivot_deg.is_some() {
        c.fail(path, with("a pivoted sheet (sheet.pivot_deg)"));
    }
    if spec.sheet.profile == SheetProfileSpec::Bessel {
        c.fail(path, with("a Bessel sheet (sheet.profile \"bessel\")"));
    }
}

/// Most scattering events a traced photon may expect before it leaves the block: past it
/// the multiple-scattering pass would not end in useful time.
pub const MAX_SCATTERINGS_PER_PHOTON: f64 = 1e4;

/// The largest value a scattering coefficient takes on the wavelength grid, µm⁻¹ (g the
/// medium's, for the power law's μ_s = μ_s′/(1 − g), largest at the shortest wavelength).
fn spectral_max(v: &SpectralValue, g: f64) -> f64 {
    match v {
        SpectralValue::Constant(c) => *c,
        SpectralValue::Table(t) => t.iter().map(|p| p[1]).fold(0.0, f64::max),
        SpectralValue::Reduced(r) => {
            r.a_per_um * (LAMBDA_MIN_NM / r.ref_nm).powf(-r.b) / (1.0 - g).max(f64::MIN_POSITIVE)
        }
    }
}

/// Multiple scattering: the photons traced in range, and a walk that ends: the expected scatterings before a photon leaves the block,
/// μ_s L (1 + μ_s L (1 − g)) with L the block's shortest side, which sets how soon light
/// leaves it (the ballistic crossing plus the diffusive steps, docs/physics.md §19), at
/// most [`MAX_SCATTERINGS_PER_PHOTON`]; μ_s the largest and g the smallest over the
/// background and the objects' own media, the issue at the path of the largest μ_s.
fn check_scattering(c: &mut Checker, spec: &JobSpec) {
    let n = spec.sampling.scattering_photons;
    if !(1_000..=1_000_000_000).contains(&n) {
        c.fail(
            "sampling.scattering_photons",
            format!("must be within 1000–1000000000, got {n}"),
        );
    }
    let m = &spec.specimen.medium;
    // the largest μ_s and the smallest g over the background and the objects' own media
    // (docs/physics.md §23), with the path of the μ_s
    let bg_g = m.anisotropy.clamp(-1.0, 1.0);
    let mut worst = (
        spectral_max(&m.scattering_per_um, bg_g),
        "specimen.medium.scattering_per_um".to_string(),
    );
    let mut g = bg_g;
    for (i, o) in spec.specimen.objects.iter().enumerate() {
        let Some(om) = o.medium() else { continue };
        let og = om.anisotropy.unwrap_or(m.anisotropy).clamp(-1.0, 1.0);
        g = g.min(og);
        // left out, the background's μ_s (its power law with this medium's g)
        let sc = om
            .scattering_per_um
            .as_ref()
            .unwrap_or(&m.scattering_per_um);
        let mu = spectral_max(sc, og);
        if mu > worst.0 {
            let field = if om.scattering_per_um.is_some() {
                "scattering_per_um"
            } else {
                "anisotropy"
            };
            worst = (mu, format!("specimen.objects[{i}].medium.{field}"));
        }
    }
    let (mu_s, path) = worst;
    if !m.multiple_scattering || mu_s.is_nan() || mu_s <= 0.0 {
        return;
    }
    let l = spec
        .specimen
        .size_um
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let expected = mu_s * l * (1.0 + mu_s * l * (1.0 - g));
    if expected.is_finite() && expected > MAX_SCATTERINGS_PER_PHOTON {
        c.fail(
            path,
            format!(
                "makes multiple scattering intractable: a photon would scatter about {expected:.3e} \
                 times before it leaves a block whose shortest side is {l:.0} µm (μ_s = {mu_s} /µm, g = {g}), over the \
                 limit of {MAX_SCATTERINGS_PER_PHOTON:e}; reduce μ_s or the block, or set \
                 specimen.medium.multiple_scattering to false"
            ),
        );
    }
}

/// The custom dyes; returns their names (duplicates included), which objects may use.
fn check_dyes(c: &mut Checker, dyes: &[DyeSpec]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for (i, d) in dyes.iter().enumerate() {
        let p = format!("dyes[{i}]");
        if d.name.trim().is_empty() {
            c.fail(format!("{p}.name"), "must not be empty");
        } else if names.iter().any(|n| n.eq_ignore_ascii_case(&d.name)) {
            c.fail(
                format!("{p}.name"),
                format!("is defined twice: {:?}", d.name),
            );
        }
        names.push(d.name.clone());
        c.positive(
            &format!("{p}.extinction_coefficient"),
            d.extinction_coefficient,
        );
        if !(d.quantum_yield.is_finite() && d.quantum_yield > 0.0 && d.quantum_yield <= 1.0) {
            c.fail(
                format!("{p}.quantum_yield"),
                format!("must be within (0, 1], got {}", d.quantum_yield),
            );
        }
        for (which, s) in [("excitation", &d.excitation), ("emission", &d.emission)] {
            match s {
                SpectrumSource::Points(pts) => c.points(&format!("{p}.{which}"), pts, None),
                SpectrumSource::Csv { csv } => c.file(&format!("{p}.{which}.csv"), csv),
            }
        }
    }
    names
}

/// `specimen.objects`: their number, each object, and the number of distinct dyes they use.
fn check_objects(c: &mut Checker, objects: &[ObjectSpec], dye_names: &[String]) -> Vec<String> {
    if objects.len() > 255 * 65536 {
        c.fail(
            "specimen.objects",
            format!("at most {} objects, got {}", 255 * 65536, objects.len()),
        );
    }
    let mut used_dyes: Vec<String> = Vec::new();
    for (i, o) in objects.iter().enumerate() {
        check_object(
            c,
            &format!("specimen.objects[{i}]"),
            o,
            dye_names,
            &mut used_dyes,
        );
    }
    if used_dyes.len() > 255 {
        c.fail(
            "specimen.objects",
            format!(
                "at most 255 different dyes in one specimen, got {}",
                used_dyes.len()
            ),
        );
    }
    used_dyes
}

/// One object: its dyes (known, and added to `used_dyes`), concentration and label, then
/// the fields of its type.
fn check_object(
    c: &mut Checker,
    p: &str,
    o: &ObjectSpec,
    dye_names: &[String],
    used_dyes: &mut Vec<String>,
) {
    let dye_known = |n: &str| dye_key(n, dye_names).is_some();
    let (_, conc, label) = o.fluor();
    let multi = matches!(
        o,
        ObjectSpec::Tissue { .. } | ObjectSpec::ProceduralNeurons { .. }
    );
    if multi && o.dye_names().is_empty() {
        c.fail(
            format!("{p}.dyes"),
            "needs at least one dye, got an empty list",
        );
    }
    for (j, dye_name) in o.dye_names().into_iter().enumerate() {
        let dp = if multi {
            format!("{p}.dyes[{j}]")
        } else {
            format!("{p}.dye")
        };
        if !dye_known(dye_name) {
            c.fail(
                dp,
                format!("no such dye: {dye_name:?} (see `lsfm dyes`, or define it in `dyes`)"),
            );
        } else if !used_dyes.iter().any(|d| d.eq_ignore_ascii_case(dye_name)) {
            used_dyes.push(dye_name.to_string());
        }
    }
    c.non_negative(&format!("{p}.concentration_uM"), conc);
    if conc > MAX_CONCENTRATION_UM {
        c.fail(
            format!("{p}.concentration_uM"),
            format!("must be ≤ {MAX_CONCENTRATION_UM:e} µM (1 M, past any dye's solubility), got {conc:e}"),
        );
    }
    if let Some(l) = label {
        if l == 0 || l > MAX_LABEL {
            c.fail(
                format!("{p}.label"),
                format!("must be within 1–{MAX_LABEL}, got {l}"),
            );
        }
    }
    check_shape(c, p, o);
    check_virtual_specimen(c, p, o);
}

/// Range checks of the box, sphere, beads and layer objects.
fn check_shape(c: &mut Checker, p: &str, o: &ObjectSpec) {
    match o {
        ObjectSpec::Box {
            center_um, size_um, ..
        } => {
            for k in 0..3 {
                c.finite(&format!("{p}.center_um[{k}]"), center_um[k]);
                c.positive(&format!("{p}.size_um[{k}]"), size_um[k]);
            }
        }
        ObjectSpec::Sphere {
            center_um,
            radius_um,
            ..
        } => {
            for (k, v) in center_um.iter().enumerate() {
                c.finite(&format!("{p}.center_um[{k}]"), *v);
            }
            c.positive(&format!("{p}.radius_um"), *radius_um);
        }
        ObjectSpec::Beads {
            count,
            radius_um,
            region_um,
            positions_um,
            ..
        } => {
            c.positive(&format!("{p}.radius_um"), *radius_um);
            if *count > 10_000_000 {
                c.fail(
                    format!("{p}.count"),
                    format!("must be ≤ 10000000, got {count}"),
                );
            }
            c.region(&format!("{p}.region_um"), region_um);
            if let Some(ps) = positions_um {
                if ps.len() != *count as usize {
                    c.fail(
                        format!("{p}.positions_um"),
                        format!("must hold `count` = {count} positions, got {}", ps.len()),
                    );
                }
                if let Some((j, _)) = ps
                    .iter()
                    .enumerate()
                    .find(|(_, q)| q.iter().any(|v| !v.is_finite()))
                {
                    c.fail(format!("{p}.positions_um[{j}]"), "must be finite");
                }
            }
        }
        ObjectSpec::Layer {
            z_um, thickness_um, ..
        } => {
            c.finite(&format!("{p}.z_um"), *z_um);
            c.positive(&format!("{p}.thickness_um"), *thickness_um);
        }
        // the virtual specimens are checked in `check_virtual_specimen`
        ObjectSpec::Swc { .. }
        | ObjectSpec::Tissue { .. }
        | ObjectSpec::ProceduralNeurons { .. }
        | ObjectSpec::Mesh { .. }
        | ObjectSpec::Volume { .. } => {}
    }
}

/// The light sheet.
fn check_sheet(c: &mut Checker, sh: &SheetSpec, n_medium: f64) {
    let bessel = sh.profile == SheetProfileSpec::Bessel;
    match (sh.thickness_um, bessel) {
        (Some(t), false) => {
            c.positive("sheet.thickness_um", t);
        }
        (None, false) => c.fail(
            "sheet.thickness_um",
            "is required for \"profile\": \"uniform\" and \"gaussian\"",
        ),
        (Some(_), true) => c.fail(
            "sheet.thickness_um",
            "does not apply to \"profile\": \"bessel\", whose thickness follows from na_outer and na_inner",
        ),
        (None, true) => {}
    }
    check_annulus(c, sh, n_medium);
    if let Some(h) = sh.height_um {
        c.positive("sheet.height_um", h);
    }
    if let Some(y) = sh.center_y_um {
        c.finite("sheet.center_y_um", y);
    }
    if let Some(x) = sh.waist_x_um {
        c.finite("sheet.waist_x_um", x);
        if sh.profile == SheetProfileSpec::Uniform {
            c.fail(
                "sheet.waist_x_um",
                "applies only to \"profile\": \"gaussian\" and \"bessel\"",
            );
        }
    }
    if sh.fusion.is_some() && sh.from != SheetFrom::Both {
        c.fail("sheet.fusion", "applies only to \"from\": \"both\"");
    }
    if let Some(s) = sh.fusion_sigma_px {
        c.within("sheet.fusion_sigma_px", s, 0.5, 64.0, " px");
        if sh.fusion != Some(FusionSpec::Contrast) {
            c.fail(
                "sheet.fusion_sigma_px",
                "applies only to \"fusion\": \"contrast\"",
            );
        }
    }
    if let Some(p) = sh.pivot_deg {
        if !(p.is_finite() && p > 0.0 && p < 90.0) {
            c.fail(
                "sheet.pivot_deg",
                format!("must be within (0, 90) degrees, exclusive, got {p}"),
            );
        }
    }
}

/// A Bessel sheet's annulus: 0 ≤ na_inner < na_outer < n of the medium, both given, and
/// neither for the other profiles.
fn check_annulus(c: &mut Checker, sh: &SheetSpec, n_medium: f64) {
    if sh.profile != SheetProfileSpec::Bessel {
        for (path, v) in [
            ("sheet.na_outer", sh.na_outer),
            ("sheet.na_inner", sh.na_inner),
        ] {
            if v.is_some() {
                c.fail(path, "applies only to \"profile\": \"bessel\"");
            }
        }
        return;
    }
    let (Some(outer), Some(inner)) = (sh.na_outer, sh.na_inner) else {
        for (path, v) in [
            ("sheet.na_outer", sh.na_outer),
            ("sheet.na_inner", sh.na_inner),
        ] {
            if v.is_none() {
                c.fail(path, "is required for \"profile\": \"bessel\"");
            }
        }
        return;
    };
    // the ring's Gaussian reaches half its width past na_outer (eq. (94a)): it must stay
    // inside the medium's index
    if !(outer.is_finite() && outer > 0.0 && outer < n_medium) {
        c.fail(
            "sheet.na_outer",
            format!("must be within (0, {n_medium}) (the medium's refractive index), got {outer}"),
        );
        return;
    }
    if !(inner.is_finite() && inner >= 0.0 && inner < outer) {
        c.fail(
            "sheet.na_inner",
            format!("must be within [0, {outer}) (below sheet.na_outer), got {inner}"),
        );
        return;
    }
    if outer - inner < 1e-3 * n_medium {
        c.fail(
            "sheet.na_inner",
            format!(
                "leaves a ring narrower than {:.4} (10⁻³ n): its beam would not end inside any specimen, got {inner} with na_outer {outer}",
                1e-3 * n_medium
            ),
        );
    }
}

/// The objective and its pixel grid.
fn check_objective(c: &mut Checker, ob: &ObjectiveSpec, limits: &Limits) {
    c.within(
        "objective.immersion_index",
        ob.immersion_index,
        1.0,
        3.0,
        "",
    );
    if c.positive("objective.na", ob.na) && ob.na >= ob.immersion_index {
        c.fail(
            "objective.na",
            format!(
                "must be < objective.immersion_index ({}), got {}",
                ob.immersion_index, ob.na
            ),
        );
    }
    c.positive("objective.magnification", ob.magnification);
    c.positive("objective.pixel_pitch_um", ob.pixel_pitch_um);
    for (k, n) in ob.pixels.iter().enumerate() {
        if *n == 0 || *n > limits.max_pixels_per_axis {
            c.fail(
                format!("objective.pixels[{k}]"),
                format!("must be within 1–{}, got {n}", limits.max_pixels_per_axis),
            );
        }
    }
    c.finite("objective.focus_offset_um", ob.focus_offset_um);
    for (k, v) in ob.center_um.iter().enumerate() {
        c.finite(&format!("objective.center_um[{k}]"), *v);
    }
}

/// A coverslip's index and thickness, both required.
fn check_coverslip(c: &mut Checker, path: &str, g: &CoverslipSpec) {
    match g.index {
        Some(n) => {
            c.within(&format!("{path}.index"), n, 1.0, 3.0, "");
        }
        None => c.fail(
            format!("{path}.index"),
            "required: the coverslip's refractive index, within 1–3, got none",
        ),
    }
    match g.thickness_um {
        Some(t) => c.positive_at_most(
            &format!("{path}.thickness_um"),
            t,
            1e4,
            " µm",
            "a coverslip, not a block of glass",
        ),
        None => c.fail(
            format!("{path}.thickness_um"),
            "required: the coverslip's thickness, µm, within (0, 1e4], got none",
        ),
    }
}

/// `specimen.boundaries: "fresnel"` refracts the geometric camera's rays at the faces; the
/// diffraction PSF's tables model the interface only through `objective.design`'s
/// aberration, so the two are not combined.
fn check_boundaries(c: &mut Checker, spec: &JobSpec) {
    if spec.specimen.boundaries == BoundariesSpec::Fresnel
        && spec.objective.psf != PsfSpec::Geometric
    {
        c.fail(
            "specimen.boundaries",
            format!(
                "\"fresnel\" refracts the geometric camera's rays and needs objective.psf \"geometric\", got \"{}\": \
                 with a diffraction PSF the interface is modelled by objective.design (docs/physics.md §21)",
                match spec.objective.psf {
                    PsfSpec::Geometric => "geometric",
                    PsfSpec::Scalar => "scalar",
                    PsfSpec::Vectorial => "vectorial",
                }
            ),
        );
    }
    if spec.specimen.boundaries == BoundariesSpec::Fresnel {
        if let Some(p) = spec.sheet.pivot_deg {
            c.fail(
                "sheet.pivot_deg",
                format!(
                    "is not modelled with specimen.boundaries \"fresnel\" yet (the swept lines that \
                     enter through the block's sides meet them near grazing incidence), got {p}°: \
                     drop the pivot or use \"index_matched\""
                ),
            );
        }
    }
}

/// `objective.design` and `objective.coverslip` (docs/physics.md §21): their ranges, a
/// diffraction PSF to aberrate, and an aperture every medium the marginal ray crosses can
/// carry (NA below each index, else the ray is totally reflected).
fn check_design(c: &mut Checker, ob: &ObjectiveSpec, n_specimen: f64) {
    let Some(d) = &ob.design else {
        if let Some(g) = &ob.coverslip {
            check_coverslip(c, "objective.coverslip", g);
            c.fail(
                "objective.coverslip",
                "needs objective.design (the conditions the objective was designed for), got a coverslip without it",
            );
        }
        return;
    };
    if ob.psf == PsfSpec::Geometric {
        c.fail(
            "objective.design",
            "needs objective.psf \"scalar\" or \"vectorial\" (the aberration is a pupil phase), got \"geometric\"",
        );
    }
    if let Some(n) = d.immersion_index {
        c.within("objective.design.immersion_index", n, 1.0, 3.0, "");
    }
    c.within(
        "objective.design.working_distance_um",
        d.working_distance_um,
        0.0,
        1e5,
        " µm",
    );
    let mut indices = vec![
        ("specimen.medium.refractive_index".to_string(), n_specimen),
        (
            "objective.design.immersion_index".to_string(),
            d.immersion_index.unwrap_or(ob.immersion_index),
        ),
    ];
    for (path, g) in [
        ("objective.design.coverslip", &d.coverslip),
        ("objective.coverslip", &ob.coverslip),
    ] {
        if let Some(g) = g {
            check_coverslip(c, path, g);
            if let Some(n) = g.index {
                indices.push((format!("{path}.index"), n));
            }
        }
    }
    if let Some((path, n)) = indices
        .iter()
        .filter(|(_, n)| n.is_finite())
        .find(|(_, n)| ob.na >= *n)
    {
        c.fail(
            "objective.na",
            format!(
                "must be < {path} ({n}) with objective.design: the marginal ray would not \
                 enter that medium, got {}",
                ob.na
            ),
        );
    }
}

/// The camera's QE curve, sensor and noise model (dark current needs `exposure_s`; each
/// sensor's own parameters only with that sensor).
fn check_camera(c: &mut Checker, spec: &JobSpec) {
    c.curve("camera.qe", &spec.camera.qe);
    let model = spec.camera.model;
    let Some(n) = &spec.camera.noise else {
        return;
    };
    if model == Some(CameraModelSpec::Ideal) {
        c.fail(
            "camera.noise",
            "has no effect with camera.model \"ideal\" (expected photoelectrons only): \
             remove it, or pick \"ccd\", \"scmos\" or \"emccd\"",
        );
    }
    c.non_negative("camera.noise.read_noise_e", n.read_noise_e);
    c.non_negative("camera.noise.dark_current_e_per_s", n.dark_current_e_per_s);
    c.positive_at_most(
        "camera.noise.gain_adu_per_e",
        n.gain_adu_per_e,
        1e6,
        " ADU/e⁻",
        "past any camera's gain",
    );
    c.non_negative("camera.noise.offset_adu", n.offset_adu);
    if !(8..=32).contains(&n.bit_depth) {
        c.fail(
            "camera.noise.bit_depth",
            format!("must be within 8–32 bits, got {}", n.bit_depth),
        );
    }
    if let Some(fw) = n.full_well_e {
        c.positive_at_most(
            "camera.noise.full_well_e",
            fw,
            1e9,
            " e⁻",
            "past any sensor's well",
        );
    }
    let only = |c: &mut Checker, field: &str, set: bool, wanted: CameraModelSpec, name: &str| {
        if set && model.is_some_and(|m| m != wanted) {
            c.fail(
                format!("camera.noise.{field}"),
                format!("applies only with camera.model \"{name}\""),
            );
        }
    };
    let emccd = CameraModelSpec::Emccd;
    only(c, "em_gain", n.em_gain.is_some(), emccd, "emccd");
    only(
        c,
        "clock_induced_charge_e",
        n.clock_induced_charge_e.is_some(),
        emccd,
        "emccd",
    );
    only(c, "maps", n.maps.is_some(), CameraModelSpec::Scmos, "scmos");
    if let Some(g) = n.em_gain {
        c.within("camera.noise.em_gain", g, 1.0, 10_000.0, "");
    }
    if let Some(cic) = n.clock_induced_charge_e {
        c.within("camera.noise.clock_induced_charge_e", cic, 0.0, 10.0, " e⁻");
    }
    if let Some(m) = &n.maps {
        c.non_negative("camera.noise.maps.offset_spread_adu", m.offset_spread_adu);
        c.within("camera.noise.maps.gain_spread", m.gain_spread, 0.0, 1.0, "");
        c.non_negative(
            "camera.noise.maps.read_noise_spread_e",
            m.read_noise_spread_e,
        );
        c.within(
            "camera.noise.maps.hot_pixel_fraction",
            m.hot_pixel_fraction,
            0.0,
            1.0,
            "",
        );
        c.non_negative(
            "camera.noise.maps.hot_pixel_dark_e_per_s",
            m.hot_pixel_dark_e_per_s,
        );
        if spec.exposure_s.is_none() && m.hot_pixel_dark_e_per_s > 0.0 && m.hot_pixel_fraction > 0.0
        {
            c.fail(
                "exposure_s",
                "is required for camera.noise.maps.hot_pixel_dark_e_per_s",
            );
        }
        // a dark-current map is electrons per second: without an exposure it would be 0
        if spec.exposure_s.is_none() && m.dark_current_file.is_some() {
            c.fail(
                "exposure_s",
                "is required for camera.noise.maps.dark_current_file",
            );
        }
    }
    if spec.exposure_s.is_none() && n.dark_current_e_per_s > 0.0 {
        c.fail(
            "exposure_s",
            "is required for camera.noise.dark_current_e_per_s",
        );
    }
}

/// Bounds past which inputs are physically absurd and the photon arithmetic overflows
/// (1e308 photons gave infinite pixels, 3e38 µM NaN ones): refused, with the bound.
pub const MAX_CONCENTRATION_UM: f64 = 1e6;
pub const MAX_POWER_W: f64 = 1e4;
pub const MAX_EXPOSURE_S: f64 = 86_400.0;
pub const MAX_PHOTONS: f64 = 1e26;

/// Longest channel name, bytes (EXR names hold 255 with the `counts.` prefix; 64 reads well).
pub const MAX_CHANNEL_NAME: usize = 64;

/// The channels (names, excitation, power or photons, filter), and `exposure_s`.
fn check_channels(c: &mut Checker, spec: &JobSpec) {
    if spec.channels.is_empty() {
        c.fail("channels", "needs at least one channel");
    }
    let mut cnames: Vec<&str> = Vec::new();
    for (i, ch) in spec.channels.iter().enumerate() {
        let p = format!("channels[{i}]");
        let n = ch.name.trim();
        // the name is an EXR channel name (which holds only 8-bit characters, and at most
        // 255 bytes with the "counts." prefix) and an OME channel name: printable ASCII
        if n.is_empty()
            || n != ch.name
            || ch.name.len() > MAX_CHANNEL_NAME
            || ch
                .name
                .chars()
                .any(|ch| !(' '..='~').contains(&ch) || ch == '/' || ch == '\\')
        {
            c.fail(
                format!("{p}.name"),
                format!(
                    "must be 1–{MAX_CHANNEL_NAME} printable ASCII characters, without slashes or surrounding spaces, got {:?}",
                    ch.name
                ),
            );
        } else if ch.name == "label"
            || ch.name.starts_with("counts.")
            || [
                ".from_minus_x",
                ".from_plus_x",
                ".ballistic",
                ".scattered_excitation",
                ".scattered_emission",
            ]
            .iter()
            .any(|s| ch.name.ends_with(s))
        {
            c.fail(
                format!("{p}.name"),
                format!(
                    "{:?} is reserved for the label, counts, side and scattering layers",
                    ch.name
                ),
            );
        } else if cnames.contains(&ch.name.as_str()) {
            c.fail(format!("{p}.name"), format!("is used twice: {:?}", ch.name));
        }
        cnames.push(&ch.name);
        c.within(
            &format!("{p}.excitation_nm"),
            ch.excitation_nm,
            LAMBDA_MIN_NM,
            LAMBDA_MAX_NM,
            " nm",
        );
        match (ch.power_w, ch.photons) {
            (Some(w), None) => {
                c.positive_at_most(
                    &format!("{p}.power_w"),
                    w,
                    MAX_POWER_W,
                    " W",
                    "a light sheet laser gives watts at most",
                );
                if spec.exposure_s.is_none() {
                    c.fail(
                        "exposure_s",
                        format!("is required because {p}.power_w is given"),
                    );
                }
            }
            (None, Some(n)) => {
                c.positive_at_most(
                    &format!("{p}.photons"),
                    n,
                    MAX_PHOTONS,
                    "",
                    "far past any laser and exposure",
                );
            }
            (Some(_), Some(_)) => c.fail(&p, "give either power_w or photons, not both"),
            (None, None) => c.fail(&p, "needs power_w (with exposure_s) or photons"),
        }
        let fp = format!("{p}.filter");
        match &ch.filter {
            FilterSpec::None => {}
            FilterSpec::BandpassNm([centre, width]) => {
                c.within(
                    &format!("{fp}.bandpass_nm[0]"),
                    *centre,
                    LAMBDA_MIN_NM,
                    LAMBDA_MAX_NM,
                    " nm",
                );
                c.positive(&format!("{fp}.bandpass_nm[1]"), *width);
            }
            FilterSpec::LongpassNm(e) => {
                c.within(
                    &format!("{fp}.longpass_nm"),
                    *e,
                    LAMBDA_MIN_NM,
                    LAMBDA_MAX_NM,
                    " nm",
                );
            }
            FilterSpec::ShortpassNm(e) => {
                c.within(
                    &format!("{fp}.shortpass_nm"),
                    *e,
                    LAMBDA_MIN_NM,
                    LAMBDA_MAX_NM,
                    " nm",
                );
            }
            FilterSpec::Tabulated(t) => c.points(&format!("{fp}.tabulated"), t, Some(1.0)),
            FilterSpec::Csv(f) => c.file(&format!("{fp}.csv"), f),
        }
    }
    if let Some(t) = spec.exposure_s {
        c.positive_at_most("exposure_s", t, MAX_EXPOSURE_S, " s", "a day");
    }
}

/// The stack: explicit z positions or start/step/count; returns the number of sections.
fn check_stack(c: &mut Checker, st: &StackSpec, limits: &Limits) -> usize {
    match (&st.z_um, st.start_um, st.step_um, st.count) {
        (Some(z), None, None, None) => {
            if z.is_empty() {
                c.fail(
                    "stack.z_um",
                    "needs at least one section, got an empty list",
                );
            } else if z.len() > limits.max_sections as usize {
                c.fail(
                    "stack.z_um",
                    format!(
                        "must list ≤ {} sections (the limit of sections per job), got {}",
                        limits.max_sections,
                        z.len()
                    ),
                );
            }
            for (k, v) in z.iter().enumerate() {
                c.finite(&format!("stack.z_um[{k}]"), *v);
            }
            z.len()
        }
        (None, Some(s), step, Some(n)) => {
            c.finite("stack.start_um", s);
            if let Some(d) = step {
                c.finite("stack.step_um", d);
            } else if n > 1 {
                c.fail(
                    "stack.step_um",
                    format!("is required when stack.count > 1, got count {n}"),
                );
            }
            if n == 0 {
                c.fail("stack.count", "must be ≥ 1, got 0 (an empty stack)");
            } else if n > limits.max_sections {
                c.fail(
                    "stack.count",
                    format!(
                        "must be ≤ {} (the limit of sections per job), got {n}",
                        limits.max_sections
                    ),
                );
            }
            n as usize
        }
        (Some(_), ..) => {
            c.fail(
                "stack",
                "give either z_um or start_um/step_um/count, not both",
            );
            0
        }
        _ => {
            c.fail("stack", "needs start_um, step_um and count, or z_um");
            0
        }
    }
}

/// `stack.order`: a list names every section index once.
fn check_order(c: &mut Checker, st: &StackSpec, n: usize) {
    let Some(StackOrderSpec::List(l)) = &st.order else {
        return;
    };
    if n > 0 && l.len() != n {
        c.fail(
            "stack.order",
            format!(
                "must list each of the {n} section indices once, got {} indices",
                l.len()
            ),
        );
    }
    let mut seen = vec![false; n];
    for (i, &k) in l.iter().enumerate() {
        let k = k as usize;
        if k >= n {
            c.fail(
                format!("stack.order[{i}]"),
                format!(
                    "must be a section index within 0–{}, got {k}",
                    n.saturating_sub(1)
                ),
            );
        } else if std::mem::replace(&mut seen[k], true) {
            c.fail(
                format!("stack.order[{i}]"),
                format!("section {k} is listed twice"),
            );
        }
    }
}

/// Longest excited-state lifetime accepted, ns: fluorescence, not phosphorescence.
pub(crate) const MAX_LIFETIME_NS: f64 = 1000.0;

/// `acquisition`: each dye's constants in range and for a dye the job knows, and with
/// bleaching on, a bleaching yield for every dye the objects use (docs/jobspec.md §12.1).
fn check_acquisition(c: &mut Checker, a: &AcquisitionSpec, custom: &[String], used: &[String]) {
    // custom dyes shadow built-ins; a built-in answers to its aliases too
    let resolve = |n: &str| dye_key(n, custom);
    for (name, d) in &a.dyes {
        let p = format!("acquisition.dyes.{name}");
        if resolve(name).is_none() {
            c.fail(
                &p,
                format!("no such dye: {name:?} (see `lsfm dyes`, or define it in `dyes`)"),
            );
        }
        if let Some(t) = d.lifetime_ns {
            c.positive_at_most(
                &format!("{p}.lifetime_ns"),
                t,
                MAX_LIFETIME_NS,
                " ns",
                "a fluorescence lifetime",
            );
        }
        if let Some(y) = d.bleaching_quantum_yield {
            c.fraction(&format!("{p}.bleaching_quantum_yield"), y);
        }
    }
    if !a.bleaching {
        return;
    }
    for u in used {
        let key = resolve(u);
        let given = a.dyes.iter().any(|(n, d)| {
            d.bleaching_quantum_yield.is_some() && key.is_some() && resolve(n) == key
        });
        let tabled = matches!(&key, Some(DyeKey::Builtin(b))
            if photophysics::lookup(b).is_some_and(|r| r.bleaching_yield.is_some()));
        if !given && !tabled {
            c.fail(
                format!("acquisition.dyes.{u}.bleaching_quantum_yield"),
                format!(
                    "is needed with acquisition.bleaching: the dye table has no published \
                     photobleaching quantum yield for {u:?}; give one within 0–1 \
                     (molecules destroyed per excitation)"
                ),
            );
        }
    }
}

/// Samples per pixel.
fn check_sampling(c: &mut Checker, sampling: &SamplingSpec) {
    let spp = sampling.samples_per_pixel;
    if spp == 0 || spp > 1 << 20 {
        c.fail(
            "sampling.samples_per_pixel",
            format!("must be within 1–{}, got {spp}", 1 << 20),
        );
    }
    if let Some(t) = sampling.target_relative_noise {
        if !(t > 0.0 && t < 1.0) {
            c.fail(
                "sampling.target_relative_noise",
                format!("must be > 0 and < 1 (a fraction of the pixel value), got {t}"),
            );
        }
    }
}

/// The work limit: pixels × samples per pixel × sections × channels.
fn check_work(c: &mut Checker, spec: &JobSpec, n_sections: usize, limits: &Limits) {
    let ob = &spec.objective;
    let spp = spec.sampling.samples_per_pixel;
    let work = ob.pixels[0] as u64
        * ob.pixels[1] as u64
        * spp as u64
        * n_sections as u64
        * spec.channels.len() as u64;
    if work > limits.max_samples {
        c.fail(
            "sampling.samples_per_pixel",
            format!(
                "pixels × samples_per_pixel × sections × channels = {work}, over the limit of {} samples per job",
                limits.max_samples
            ),
        );
    }
}

// ---- virtual specimens from morphologies, meshes and volumes (api/specimen.md) ----

impl Checker {
    fn vec3_finite(&mut self, path: &str, v: &[f64; 3]) {
        for (k, x) in v.iter().enumerate() {
            self.finite(&format!("{path}[{k}]"), *x);
        }
    }
    fn region(&mut self, path: &str, r: &Option<[[f64; 3]; 2]>) {
        if let Some([lo, hi]) = r {
            for k in 0..3 {
                if !(lo[k].is_finite() && hi[k].is_finite() && hi[k] > lo[k]) {
                    self.fail(
                        path,
                        format!("needs min < max on axis {k}, got {} and {}", lo[k], hi[k]),
                    );
                }
            }
        }
    }
    fn labels_fit(&mut self, path: &str, label: Option<u32>, n: u64) {
        let first = label.unwrap_or(1) as u64;
        if n > 0 && first + n - 1 > MAX_LABEL as u64 {
            self.fail(
                path,
                format!(
                    "labels {first}…{} (one per neuron) must stay within 1–{MAX_LABEL}",
                    first + n - 1
                ),
            );
        }
    }
    fn compartments(&mut self, path: &str, v: &[Compartment]) {
        if v.is_empty() {
            self.fail(
                path,
                "needs at least one of soma, axon, basal, apical, other; got an empty list",
            );
        }
    }
    fn fraction(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
            self.fail(path, format!("must be within 0–1, got {v}"));
        }
    }
}

/// Range checks of the swc, tissue, procedural_neurons, mesh and volume objects.
fn check_virtual_specimen(c: &mut Checker, p: &str, o: &ObjectSpec) {
    match o {
        ObjectSpec::Swc {
            file,
            position_um,
            rotation_deg,
            scale,
            compartments,
            ..
        } => {
            c.file(&format!("{p}.file"), file);
            c.vec3_finite(&format!("{p}.position_um"), position_um);
            c.vec3_finite(&format!("{p}.rotation_deg"), rotation_deg);
            c.positive(&format!("{p}.scale"), *scale);
            c.compartments(&format!("{p}.compartments"), compartments);
        }
        ObjectSpec::Tissue {
            files,
            directory,
            placement_csv,
            count,
            region_um,
            labelled_fraction,
            scale,
            label,
            compartments,
            ..
        } => {
            match (files.is_empty(), directory, placement_csv) {
                (true, None, None) => c.fail(
                    p,
                    "needs `files`, `directory` or `placement_csv` to name the neurons",
                ),
                (false, Some(_), _) => c.fail(
                    format!("{p}.directory"),
                    "give either `files` or `directory`, not both",
                ),
                _ => {}
            }
            for (j, f) in files.iter().enumerate() {
                c.file(&format!("{p}.files[{j}]"), f);
            }
            if let Some(d) = directory {
                c.file(&format!("{p}.directory"), d);
            }
            if let Some(f) = placement_csv {
                c.file(&format!("{p}.placement_csv"), f);
                if count.is_some() {
                    c.fail(
                        format!("{p}.count"),
                        "applies to random placement only, not with placement_csv",
                    );
                }
            }
            if let Some(n) = count {
                if *n == 0 || *n > 1_000_000 {
                    c.fail(
                        format!("{p}.count"),
                        format!("must be within 1–1000000, got {n}"),
                    );
                }
            }
            c.region(&format!("{p}.region_um"), region_um);
            c.fraction(&format!("{p}.labelled_fraction"), *labelled_fraction);
            c.positive(&format!("{p}.scale"), *scale);
            let n = count.map_or(files.len() as u64, |n| n as u64);
            c.labels_fit(&format!("{p}.label"), *label, n);
            c.compartments(&format!("{p}.compartments"), compartments);
        }
        ObjectSpec::ProceduralNeurons {
            count,
            region_um,
            labelled_fraction,
            label,
            compartments,
            soma_radius_um,
            arbor_radius_um,
            axon_length_um,
            ..
        } => {
            if *count == 0 || *count > 1_000_000 {
                c.fail(
                    format!("{p}.count"),
                    format!("must be within 1–1000000, got {count}"),
                );
            }
            c.region(&format!("{p}.region_um"), region_um);
            c.fraction(&format!("{p}.labelled_fraction"), *labelled_fraction);
            c.within(
                &format!("{p}.soma_radius_um"),
                *soma_radius_um,
                0.5,
                50.0,
                " µm",
            );
            c.within(
                &format!("{p}.arbor_radius_um"),
                *arbor_radius_um,
                5.0,
                2000.0,
                " µm",
            );
            c.within(
                &format!("{p}.axon_length_um"),
                *axon_length_um,
                0.0,
                5000.0,
                " µm",
            );
            c.labels_fit(&format!("{p}.label"), *label, *count as u64);
            c.compartments(&format!("{p}.compartments"), compartments);
        }
        ObjectSpec::Mesh {
            file,
            position_um,
            rotation_deg,
            scale,
            ..
        } => {
            c.file(&format!("{p}.file"), file);
            c.vec3_finite(&format!("{p}.position_um"), position_um);
            c.vec3_finite(&format!("{p}.rotation_deg"), rotation_deg);
            c.positive(&format!("{p}.scale"), *scale);
        }
        ObjectSpec::Volume {
            file,
            header,
            voxel_size_um,
            position_um,
            scale,
            threshold,
            labels_file,
            ..
        } => {
            c.file(&format!("{p}.file"), file);
            if let Some(h) = header {
                c.file(&format!("{p}.header"), h);
            }
            if let Some(l) = labels_file {
                c.file(&format!("{p}.labels_file"), l);
            }
            for (k, v) in voxel_size_um.iter().enumerate() {
                c.positive(&format!("{p}.voxel_size_um[{k}]"), *v);
            }
            if let Some(pos) = position_um {
                c.vec3_finite(&format!("{p}.position_um"), pos);
            }
            c.positive(&format!("{p}.scale"), *scale);
            c.finite(&format!("{p}.threshold"), *threshold);
        }
        // the procedural shapes are checked in `check_shape`
        ObjectSpec::Box { .. }
        | ObjectSpec::Sphere { .. }
        | ObjectSpec::Beads { .. }
        | ObjectSpec::Layer { .. } => {}
    }
}
