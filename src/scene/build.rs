//! The build step: a validated [`JobSpec`] (plain data) becomes a [`Scene`] of render types.
//! Files a spec names (spectra, filter and QE curves) are read here, through a [`DataDir`]
//! that keeps every path inside the job's data directory; the renderer itself does no I/O.

use super::{Channel, Scene};
use crate::files::{err, BuildError, DataDir};
use crate::physics::dye::{self, Dye};
use crate::physics::filter::{curve_from_points, Filter};
use crate::physics::index_mismatch::IndexMismatch;
use crate::physics::noise::{NoiseModel, Sensor};
use crate::physics::objective::{Objective, Side};
use crate::physics::psf::{PsfModel, PsfTable, MAX_TABLE_WORK};
use crate::physics::psf_depth::{DepthPlan, DepthPsf};
use crate::physics::sensor_maps::{GivenMaps, MapParams};
use crate::physics::sheet::{Fusion, Propagation, SheetGeometry, SheetShape, Sides};
use crate::physics::spectrum::{bin_wavelength, Spectrum, LAMBDA_MIN_NM};
use crate::physics::transport::fresnel::reflectance;
use crate::physics::units;
use crate::spec::{
    dye_key, CameraModelSpec, CurveSpec, FilterSpec, FusionSpec, JobSpec, ObjectiveSide, PsfSpec,
    SheetFrom, SheetProfileSpec, SpectralValue, SpectrumSource, DEFAULT_CIC_E, DEFAULT_EM_GAIN,
};
use crate::specimen::{self, Medium};
use std::sync::Arc;

/// A medium coefficient on the wavelength grid; `g` turns the power law's μ_s′ into μ_s
/// (docs/physics.md, eq. (9a)).
fn spectral(v: &SpectralValue, path: &str, g: f64) -> Result<Spectrum, BuildError> {
    match v {
        SpectralValue::Constant(c) => Ok(Spectrum::constant(*c)),
        SpectralValue::Reduced(r) => Ok(Spectrum::from_fn(|l| {
            r.a_per_um * (l / r.ref_nm).powf(-r.b) / (1.0 - g)
        })),
        SpectralValue::Table(t) if t.len() == 1 => Ok(Spectrum::constant(t[0][1])),
        SpectralValue::Table(t) => {
            // held constant beyond the table's ends (a medium does not vanish outside them)
            let (first, last) = (t[0], t[t.len() - 1]);
            let s = Spectrum::from_points(t).map_err(|e| err(path, e.to_string()))?;
            Ok(Spectrum::from_fn(|l| {
                if l < first[0] {
                    first[1]
                } else if l > last[0] {
                    last[1]
                } else {
                    s.at(l)
                }
            }))
        }
    }
}

fn custom_dye(spec: &crate::spec::DyeSpec, i: usize, data: &DataDir) -> Result<Dye, BuildError> {
    let p = format!("dyes[{i}]");
    let load = |which: &str, s: &SpectrumSource| -> Result<Spectrum, BuildError> {
        let jp = format!("{p}.{which}");
        let pts = match s {
            SpectrumSource::Points(pts) => pts.clone(),
            SpectrumSource::Csv { csv } => data.csv_points(&format!("{jp}.csv"), csv)?,
        };
        Spectrum::from_points(&pts).map_err(|e| err(&jp, e.to_string()))
    };
    let ex = load("excitation", &spec.excitation)?;
    let em = load("emission", &spec.emission)?;
    Dye::new(
        &spec.name,
        spec.extinction_coefficient,
        spec.quantum_yield,
        &ex,
        &em,
        "job spec",
    )
    .map_err(|e| err(&p, e.to_string()))
}

fn curve(c: &CurveSpec, path: &str, data: &DataDir) -> Result<Spectrum, BuildError> {
    match c {
        CurveSpec::Ideal => Ok(Spectrum::constant(1.0)),
        CurveSpec::Tabulated(t) => {
            curve_from_points(t).map_err(|e| err(format!("{path}.tabulated"), e.to_string()))
        }
        CurveSpec::Csv(f) => {
            let jp = format!("{path}.csv");
            curve_from_points(&data.csv_points(&jp, f)?).map_err(|e| err(jp, e.to_string()))
        }
    }
}

/// The voxel dye index of `name` in a scene's dye table: 1-based (0 is no dye).
pub fn dye_index(dyes: &[Dye], name: &str) -> Option<u8> {
    dyes.iter()
        .position(|d| d.answers_to(name))
        .map(|i| (i + 1) as u8)
}

/// The specimen's dyes: the ones the objects use (every dye of an object that lists
/// several), in order of first use; custom dyes shadow built-ins. Voxel dye index i refers
/// to entry i − 1.
pub fn scene_dyes(spec: &JobSpec, data: &DataDir) -> Result<Vec<Dye>, BuildError> {
    let mut customs = Vec::new();
    for (i, d) in spec.dyes.iter().enumerate() {
        customs.push(custom_dye(d, i, data)?);
    }
    let mut dyes: Vec<Dye> = Vec::new();
    for (i, o) in spec.specimen.objects.iter().enumerate() {
        for name in o.dye_names() {
            if dyes.iter().any(|d| d.answers_to(name)) {
                continue;
            }
            let d = customs
                .iter()
                .find(|d| d.answers_to(name))
                .cloned()
                .or_else(|| dye::find_builtin(name).cloned())
                .ok_or_else(|| {
                    err(
                        format!("specimen.objects[{i}].dye"),
                        format!("no such dye: {name:?}"),
                    )
                })?;
            dyes.push(with_photophysics(d, &spec.acquisition, &spec.dyes));
        }
    }
    Ok(dyes)
}

/// A dye with the lifetime and bleaching yield the job gives it in `acquisition.dyes`
/// (under its name or, for a built-in, an alias) over the table's.
fn with_photophysics(
    mut d: Dye,
    a: &crate::spec::AcquisitionSpec,
    custom: &[crate::spec::DyeSpec],
) -> Dye {
    let names: Vec<&str> = custom.iter().map(|c| c.name.as_str()).collect();
    let key = dye_key(&d.name, &names);
    for (name, p) in &a.dyes {
        if key.is_none() || dye_key(name, &names) != key {
            continue;
        }
        if let Some(t) = p.lifetime_ns {
            d.lifetime_ns = Some(t);
            d.lifetime_from = "job".into();
        }
        if let Some(y) = p.bleaching_quantum_yield {
            d.bleaching_yield = Some(y);
            d.bleaching_from = "job".into();
        }
    }
    d
}

/// A value [`JobSpec::fill_defaults`] fills: an error naming its JSON path where a spec
/// reaches the build without it (the build never guesses a default of its own).
fn filled<T>(v: Option<T>, path: &str) -> Result<T, BuildError> {
    v.ok_or_else(|| {
        err(
            path,
            "missing: the spec's defaults were not filled (fill_defaults)",
        )
    })
}

/// What a scene holds besides its grid: the dyes, medium, sheet, objective, camera and
/// channels. Built from the spec and its small files (spectra, filter and QE curves) without
/// filling the specimen's grid, so `lsfm check` and the memory estimate can use it.
#[derive(Clone, Debug)]
pub struct Optics {
    pub dyes: Vec<Dye>,
    pub medium: Medium,
    /// The objects' own media, by medium index − 1 (docs/physics.md §23).
    pub media: Vec<Medium>,
    pub sheet: SheetGeometry,
    pub objective: Objective,
    pub qe: Spectrum,
    pub channels: Vec<Channel>,
    pub noise: Option<NoiseModel>,
    /// The detection PSF's model, and the reach b_max = k_max |Δz|_max its table needs
    /// (docs/physics.md, eq. (77)).
    pub psf: PsfModel,
    pub psf_reach: f64,
    /// With `objective.design`: the aberrated PSF's plan (docs/physics.md §21).
    pub psf_depth: Option<DepthSetup>,
}

impl Optics {
    /// Bytes the detection PSF's tables hold once built, plus the Bessel factors one
    /// table's build holds meanwhile (docs/jobspec.md, "Memory"), and the JSON path that
    /// sizes them: 0 for the geometric PSF.
    pub fn psf_table_bytes(&self) -> (u64, &'static str) {
        match (self.psf, &self.psf_depth) {
            (PsfModel::Geometric, _) => (0, "objective.psf"),
            (_, Some(d)) => (d.plan.bytes + d.plan.build_bytes, "objective.design"),
            (model, None) => {
                let sin_alpha = self.objective.sin2_theta_max().sqrt();
                let plan = PsfTable::plan(model, sin_alpha, self.psf_reach);
                (plan.bytes + plan.build_bytes, "objective.psf")
            }
        }
    }
}

/// What the aberrated PSF's tables are built from: the indices, the plan, and the
/// coverslip's face (z and the z-sign toward the objective).
#[derive(Clone, Copy, Debug)]
pub struct DepthSetup {
    pub mismatch: IndexMismatch,
    pub plan: DepthPlan,
    pub surface_z: f64,
    pub toward: f64,
}

/// Builds the scene of a validated job spec with its defaults filled in; the specimen's
/// grid may take at most `grid_budget_bytes` (a [`BuildError`] at `specimen` beyond that).
pub fn build(spec: &JobSpec, data: &DataDir, grid_budget_bytes: u64) -> Result<Scene, BuildError> {
    let o = optics(spec, data)?;
    assemble(spec, o, data, grid_budget_bytes)
}

/// The scene of a spec whose [`Optics`] are built: its specimen's grid filled (within
/// `grid_budget_bytes`) and joined to them.
pub fn assemble(
    spec: &JobSpec,
    o: Optics,
    data: &DataDir,
    grid_budget_bytes: u64,
) -> Result<Scene, BuildError> {
    let _span = tracing::info_span!("build_scene", job = %spec.name).entered();
    let dye_index = |name: &str| dye_index(&o.dyes, name);
    let (grid, report) = specimen::build_specimen_within(
        &spec.specimen,
        spec.seed,
        &dye_index,
        data,
        grid_budget_bytes,
    )?;
    // the callers show them (`lsfm check`/`render` on stderr, summary.json, the job status)
    for w in &report.warnings {
        tracing::debug!(job = %spec.name, "{w}");
    }
    let mut max_density = vec![0.0f64; o.dyes.len()];
    grid.for_each_occupied(|_, _, _, tag, c| {
        let d = (tag >> 24) as usize - 1;
        max_density[d] = max_density[d].max(units::number_density(c as f64));
    });
    let psf_depth = o.psf_depth.map(|d| {
        let _span = tracing::info_span!("psf_depth_tables", model = o.psf.name()).entered();
        Arc::new(DepthPsf::build(
            o.psf,
            d.mismatch,
            d.plan,
            d.surface_z,
            d.toward,
        ))
    });
    let psf = match o.psf {
        PsfModel::Geometric => None,
        _ if psf_depth.is_some() => None,
        model => {
            let _span = tracing::info_span!("psf_table", model = model.name()).entered();
            let sin_alpha = o.objective.sin2_theta_max().sqrt();
            Some(Arc::new(PsfTable::build(model, sin_alpha, o.psf_reach)))
        }
    };
    // the pass runs where light scatters anywhere: in the background or in an object's
    // own medium (docs/physics.md §23)
    let scatters = std::iter::once(&o.medium)
        .chain(&o.media)
        .any(|m| m.mu_s.max() > 0.0);
    let scattering_photons = (spec.specimen.medium.multiple_scattering && scatters)
        .then_some(spec.sampling.scattering_photons);
    let faces = match spec.specimen.boundaries {
        crate::spec::BoundariesSpec::IndexMatched => None,
        crate::spec::BoundariesSpec::Fresnel => crate::physics::boundary::Faces::between(
            o.medium.refractive_index,
            o.objective.immersion_index,
        ),
    };
    if faces.is_some() {
        refuse_steps_at_faces(spec, &grid, &o.medium, &o.media)?;
    }
    let mut warnings = report.warnings;
    if let Some(r0) = largest_step_reflectance(&o.medium, &o.media, &grid) {
        if scattering_photons.is_none() {
            warnings.push(format!(
                "specimen.objects: index steps reflect up to {:.3} % of the sheet at each \
                 face between indices it crosses, which only the multiple-scattering pass \
                 carries on; without it (multiple_scattering false, or nothing scatters) that \
                 light is left out (docs/physics.md §25)",
                100.0 * r0
            ));
        }
    }
    Ok(Scene {
        name: spec.name.clone(),
        seed: spec.seed,
        grid,
        medium: o.medium,
        media: o.media,
        dyes: o.dyes,
        max_density,
        sheet: o.sheet,
        objective: o.objective,
        qe: o.qe,
        channels: o.channels,
        sections_z: spec.stack.positions(),
        samples_per_pixel: spec.sampling.samples_per_pixel,
        sampler: spec.sampling.sampler,
        target_relative_noise: spec.sampling.target_relative_noise,
        exposure_s: spec.exposure_s,
        saturation: spec.acquisition.saturation && spec.exposure_s.is_some(),
        bleaching: spec.acquisition.bleaching,
        order: spec.stack.acquisition_order(spec.stack.positions().len()),
        noise: o.noise,
        psf,
        psf_depth,
        scattering_photons,
        faces,
        warnings,
    })
}

/// The largest normal-incidence reflectance R₀ between two of the indices the grid's media
/// hold (the background's and each object medium's), where some differ: what the sheet
/// loses to reflection at the worst index step it can cross (docs/physics.md, eq. (144)).
fn largest_step_reflectance(
    background: &crate::specimen::Medium,
    media: &[crate::specimen::Medium],
    grid: &crate::specimen::Grid,
) -> Option<f64> {
    if !grid.has_media() {
        return None;
    }
    let n: Vec<f64> = std::iter::once(background)
        .chain(media)
        .map(|m| m.refractive_index)
        .collect();
    let r0 = n
        .iter()
        .flat_map(|a| n.iter().map(move |b| reflectance(*a, *b, 1.0)))
        .fold(0.0, f64::max);
    (r0 > 0.0).then_some(r0)
}

/// The camera of a validated, default-filled spec: `None` for the ideal camera
/// (docs/physics.md §8).
fn camera_model(spec: &JobSpec, data: &DataDir) -> Result<Option<NoiseModel>, BuildError> {
    let model = spec.camera.sensor();
    let Some(n) = spec.camera.noise.as_ref() else {
        return Ok(None);
    };
    let t = spec.exposure_s.unwrap_or(0.0);
    let dark_e = n.dark_current_e_per_s * t;
    let sensor = match model {
        CameraModelSpec::Ideal => return Ok(None),
        CameraModelSpec::Ccd => Sensor::Ccd,
        CameraModelSpec::Emccd => Sensor::Emccd {
            em_gain: n.em_gain.unwrap_or(DEFAULT_EM_GAIN),
            cic_e: n.clock_induced_charge_e.unwrap_or(DEFAULT_CIC_E),
        },
        CameraModelSpec::Scmos => {
            let m = n.maps.clone().unwrap_or_default();
            let [w, h] = spec.objective.pixels;
            Sensor::scmos(
                MapParams {
                    seed: m.seed,
                    offset_adu: n.offset_adu,
                    offset_spread_adu: m.offset_spread_adu,
                    gain_adu_per_e: n.gain_adu_per_e,
                    gain_spread: m.gain_spread,
                    read_noise_e: n.read_noise_e,
                    read_noise_spread_e: m.read_noise_spread_e,
                    dark_e,
                    hot_pixel_fraction: m.hot_pixel_fraction,
                    hot_dark_e: m.hot_pixel_dark_e_per_s * t,
                    given: GivenMaps {
                        offset_adu: given_map(&m.offset_file, "offset_file", [w, h], 1.0, data)?,
                        gain_adu_per_e: given_map(&m.gain_file, "gain_file", [w, h], 1.0, data)?,
                        read_noise_e: given_map(
                            &m.read_noise_file,
                            "read_noise_file",
                            [w, h],
                            1.0,
                            data,
                        )?,
                        dark_e: given_map(
                            &m.dark_current_file,
                            "dark_current_file",
                            [w, h],
                            t,
                            data,
                        )?,
                    },
                },
                w as usize * h as usize,
            )
        }
    };
    Ok(Some(NoiseModel {
        read_noise_e: n.read_noise_e,
        dark_e,
        gain_adu_per_e: n.gain_adu_per_e,
        offset_adu: n.offset_adu,
        bit_depth: n.bit_depth,
        seed: n.seed.unwrap_or(spec.seed),
        full_well_e: n.full_well_e,
        sensor,
    }))
}

/// A measured sCMOS map named by `camera.noise.maps.<field>`: a sensor-sized image (TIFF
/// or raw with a header, as volumes are read), every value finite and ≥ 0 (gains > 0),
/// times `scale` (the exposure, for a dark current).
fn given_map(
    file: &Option<String>,
    field: &str,
    [w, h]: [u32; 2],
    scale: f64,
    data: &DataDir,
) -> Result<Option<Arc<Vec<f32>>>, BuildError> {
    let Some(file) = file else {
        return Ok(None);
    };
    let path = format!("camera.noise.maps.{field}");
    let v = specimen::volume::read(data, &path, file, None).map_err(|e| err(&e.path, e.message))?;
    if v.dims != [w as usize, h as usize, 1] {
        return Err(err(
            &path,
            format!(
                "{file}: must be one image of the sensor's {w} × {h} pixels (objective.pixels), got {} × {} × {}",
                v.dims[0], v.dims[1], v.dims[2]
            ),
        ));
    }
    let gain = field == "gain_file";
    if let Some(i) = v
        .data
        .iter()
        .position(|x| !x.is_finite() || *x < 0.0 || (gain && *x <= 0.0))
    {
        let (col, row) = (i % w as usize, i / w as usize);
        return Err(err(
            &path,
            format!(
                "{file}: pixel (column {col}, row {row}) is out of range: every value must be finite and {}",
                if gain { "> 0" } else { "≥ 0" }
            ),
        ));
    }
    Ok(Some(Arc::new(
        v.data.iter().map(|x| (*x as f64 * scale) as f32).collect(),
    )))
}

/// With refracting faces (docs/physics.md §22), an object medium whose refractive index
/// differs from the background's may not reach a face of the block: the faces refract
/// between the background's index and the immersion's (docs/physics.md §24). The first
/// such object is refused at its medium's `refractive_index`.
fn refuse_steps_at_faces(
    spec: &JobSpec,
    grid: &specimen::Grid,
    bg: &Medium,
    media: &[Medium],
) -> Result<(), BuildError> {
    let stepped = |m: u8| {
        m != 0
            && media
                .get(m as usize - 1)
                .is_some_and(|o| o.refractive_index != bg.refractive_index)
    };
    if !grid.has_media() || !(1..=media.len()).any(|m| stepped(m as u8)) {
        return Ok(());
    }
    let [nx, ny, nz] = grid.dims;
    let mut found = 0u8;
    'faces: for (a, b, c) in [(0, 1, 2), (1, 0, 2), (2, 0, 1)] {
        let dims = [nx, ny, nz];
        for side in [0, dims[a] - 1] {
            for i in 0..dims[b] {
                for j in 0..dims[c] {
                    let mut v = [0; 3];
                    (v[a], v[b], v[c]) = (side, i, j);
                    let m = grid.medium(v[0], v[1], v[2]);
                    if stepped(m) {
                        found = m;
                        break 'faces;
                    }
                }
            }
        }
    }
    if found == 0 {
        return Ok(());
    }
    let mut next = 0u8;
    for (i, o) in spec.specimen.objects.iter().enumerate() {
        if specimen::object_medium_index(o, &spec.specimen.medium, &mut next) == found {
            let n = media[found as usize - 1].refractive_index;
            return Err(err(
                format!("specimen.objects[{i}].medium.refractive_index"),
                format!(
                    "differs from specimen.medium.refractive_index ({}) in an object that \
                     reaches a face of the block, where specimen.boundaries \"fresnel\" \
                     refracts between the background's index and the immersion's only; keep \
                     the object inside the block, or give it the background's index or \
                     \"index_matched\" faces, got {n}",
                    bg.refractive_index
                ),
            ));
        }
    }
    Ok(())
}

/// The objects' own media in medium-index order ([`specimen::object_medium_index`]), each
/// coefficient on the wavelength grid as the background's (docs/physics.md §23).
fn object_media(spec: &JobSpec) -> Result<Vec<Medium>, BuildError> {
    let mut next = 0u8;
    let mut media = Vec::new();
    for (i, o) in spec.specimen.objects.iter().enumerate() {
        if specimen::object_medium_index(o, &spec.specimen.medium, &mut next) == 0 {
            continue;
        }
        let Some(m) = o.medium() else { continue };
        let p = format!("specimen.objects[{i}].medium");
        let g = filled(m.anisotropy, &format!("{p}.anisotropy"))?;
        let a = filled(
            m.absorption_per_um.as_ref(),
            &format!("{p}.absorption_per_um"),
        )?;
        let sc = filled(
            m.scattering_per_um.as_ref(),
            &format!("{p}.scattering_per_um"),
        )?;
        media.push(Medium {
            refractive_index: filled(m.refractive_index, &format!("{p}.refractive_index"))?,
            mu_a: spectral(a, &format!("{p}.absorption_per_um"), g)?,
            mu_s: spectral(sc, &format!("{p}.scattering_per_um"), g)?,
            anisotropy: g,
        });
    }
    Ok(media)
}

/// The [`Optics`] of a validated job spec with its defaults filled in.
pub fn optics(spec: &JobSpec, data: &DataDir) -> Result<Optics, BuildError> {
    let dyes = scene_dyes(spec, data)?;
    let m = &spec.specimen.medium;
    let medium = Medium {
        refractive_index: m.refractive_index,
        mu_a: spectral(
            &m.absorption_per_um,
            "specimen.medium.absorption_per_um",
            m.anisotropy,
        )?,
        mu_s: spectral(
            &m.scattering_per_um,
            "specimen.medium.scattering_per_um",
            m.anisotropy,
        )?,
        anisotropy: m.anisotropy,
    };
    let media = object_media(spec)?;

    // the sheet as the job describes it; each channel resolves its own (below). The
    // defaults are JobSpec::fill_defaults's: the build reads them, it does not repeat them
    let sh = &spec.sheet;
    let shape = match sh.profile {
        SheetProfileSpec::Uniform => SheetShape::Uniform {
            thickness_um: filled(sh.thickness_um, "sheet.thickness_um")?,
        },
        SheetProfileSpec::Gaussian => SheetShape::gaussian_from_fwhm(
            filled(sh.thickness_um, "sheet.thickness_um")?,
            filled(sh.waist_x_um, "sheet.waist_x_um")?,
        ),
        SheetProfileSpec::Bessel => SheetShape::Bessel {
            na_outer: filled(sh.na_outer, "sheet.na_outer")?,
            na_inner: filled(sh.na_inner, "sheet.na_inner")?,
            focus_x_um: filled(sh.waist_x_um, "sheet.waist_x_um")?,
        },
    };
    // the x-range a Bessel sheet's table covers
    let xs = block_x_range(spec);
    let sheet = SheetGeometry {
        shape,
        height_um: filled(sh.height_um, "sheet.height_um")?,
        center_y_um: filled(sh.center_y_um, "sheet.center_y_um")?,
        propagation: match sh.from {
            SheetFrom::MinusX | SheetFrom::Both => Propagation::PlusX,
            SheetFrom::PlusX => Propagation::MinusX,
        },
        sides: match sh.from {
            SheetFrom::Both => Sides::Both(match filled(sh.fusion, "sheet.fusion")? {
                FusionSpec::Simultaneous => Fusion::Simultaneous,
                FusionSpec::Sum => Fusion::Sum,
                FusionSpec::Mean => Fusion::Mean,
                FusionSpec::Contrast => Fusion::Contrast {
                    sigma_px: filled(sh.fusion_sigma_px, "sheet.fusion_sigma_px")?,
                },
            }),
            _ => Sides::One,
        },
        pivot_rad: sh.pivot_deg.map_or(0.0, f64::to_radians),
    };

    let o = &spec.objective;
    let objective = Objective {
        na: o.na,
        immersion_index: o.immersion_index,
        magnification: o.magnification,
        pixel_pitch_um: o.pixel_pitch_um,
        width: o.pixels[0],
        height: o.pixels[1],
        side: match o.side {
            ObjectiveSide::PlusZ => Side::PlusZ,
            ObjectiveSide::MinusZ => Side::MinusZ,
        },
        focus_offset_um: o.focus_offset_um,
        center_um: o.center_um,
    };

    let mut channels = Vec::new();
    for (i, c) in spec.channels.iter().enumerate() {
        let p = format!("channels[{i}]");
        let photons = match (c.photons, c.power_w, spec.exposure_s) {
            (Some(n), _, _) => n,
            (None, Some(w), Some(t)) => units::photons_from_power(w, t, c.excitation_nm),
            _ => return Err(err(&p, "needs power_w (with exposure_s) or photons")),
        };
        let filter = match &c.filter {
            FilterSpec::None => Filter::None,
            FilterSpec::BandpassNm([centre_nm, width_nm]) => Filter::Bandpass {
                centre_nm: *centre_nm,
                width_nm: *width_nm,
            },
            FilterSpec::LongpassNm(e) => Filter::Longpass { edge_nm: *e },
            FilterSpec::ShortpassNm(e) => Filter::Shortpass { edge_nm: *e },
            FilterSpec::Tabulated(t) => Filter::Tabulated(
                curve_from_points(t)
                    .map_err(|e| err(format!("{p}.filter.tabulated"), e.to_string()))?,
            ),
            FilterSpec::Csv(f) => Filter::Tabulated(curve(
                &CurveSpec::Csv(f.clone()),
                &format!("{p}.filter"),
                data,
            )?),
        };
        channels.push(Channel {
            name: c.name.clone(),
            lambda_ex_nm: c.excitation_nm,
            photons,
            sheet: sheet.for_channel(medium.refractive_index, c.excitation_nm, xs),
            transmission: filter.transmission(),
            filter,
        });
    }

    let noise = camera_model(spec, data)?;
    let psf = match o.psf {
        PsfSpec::Geometric => PsfModel::Geometric,
        PsfSpec::Scalar => PsfModel::Scalar,
        PsfSpec::Vectorial => PsfModel::Vectorial,
    };
    let psf_reach = psf_reach(spec, &objective, &dyes, &channels);
    let psf_depth = match &o.design {
        Some(d) if psf != PsfModel::Geometric => Some(depth_setup(
            spec, d, &objective, psf, &dyes, &channels, psf_reach,
        )?),
        _ => None,
    };
    if psf != PsfModel::Geometric && psf_depth.is_none() {
        let plan = PsfTable::plan(psf, objective.sin2_theta_max().sqrt(), psf_reach);
        if plan.work > MAX_TABLE_WORK {
            return Err(err(
                "objective.psf",
                format!(
                    "the {} PSF's table would take {} planes of up to {} radii ({:.1e} \
                     multiply-adds, at most {MAX_TABLE_WORK:.0e}): the sheet's support \
                     (±{:.1} µm about the focal plane) is too deep for this NA; use a \
                     thinner sheet, or \"geometric\"",
                    psf.name(),
                    plan.planes,
                    plan.radii,
                    plan.work,
                    defocus_reach(spec, &objective, &channels),
                ),
            ));
        }
    }

    Ok(Optics {
        dyes,
        medium,
        media,
        sheet,
        objective,
        qe: curve(&spec.camera.qe, "camera.qe", data)?,
        channels,
        noise,
        psf,
        psf_reach,
        psf_depth,
    })
}

/// The aberrated PSF's setup of `objective.design` (docs/physics.md §21): the indices, the
/// coverslip on the block's face toward the objective, the emitters' depths (the sections'
/// sheet supports within the block), the wavenumbers any dye emits at, and the plan,
/// refused at `objective.design` past the work limit of one table.
fn depth_setup(
    spec: &JobSpec,
    d: &crate::spec::DesignSpec,
    objective: &Objective,
    psf: PsfModel,
    dyes: &[Dye],
    channels: &[Channel],
    b_max: f64,
) -> Result<DepthSetup, BuildError> {
    let o = &spec.objective;
    let design_glass = d.coverslip.as_ref();
    let used_glass = o.coverslip.as_ref().or(design_glass);
    let glass = |g: Option<&crate::spec::CoverslipSpec>| {
        g.map_or((1.0, 0.0), |g| {
            (g.index.unwrap_or(1.0), g.thickness_um.unwrap_or(0.0))
        })
    };
    let (n_g, t_g) = glass(used_glass);
    let (n_gd, t_gd) = glass(design_glass);
    let mismatch = IndexMismatch {
        na: o.na,
        n_specimen: spec.specimen.medium.refractive_index,
        n_immersion: o.immersion_index,
        n_immersion_design: d.immersion_index.unwrap_or(o.immersion_index),
        working_distance_um: d.working_distance_um,
        n_coverslip: n_g,
        t_coverslip_um: t_g,
        n_coverslip_design: n_gd,
        t_coverslip_design_um: t_gd,
    };
    let s = &spec.specimen;
    let z_lo = specimen::block_origin(s)[2];
    let z_hi = z_lo + s.size_um[2];
    let toward = objective.side.sign();
    let surface_z = if toward > 0.0 { z_hi } else { z_lo };
    // the emitters' z: every section's sheet support, within the block
    let (x0, x1) = block_x_range(spec);
    let h = channels
        .iter()
        .map(|c| c.sheet.max_half_support(x0, x1))
        .fold(0.0, f64::max);
    let zs = spec.stack.positions();
    let lo = zs.iter().copied().fold(f64::INFINITY, f64::min) - h;
    let hi = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max) + h;
    let (lo, hi) = (lo.max(z_lo), hi.min(z_hi).max(lo.max(z_lo)));
    let depth_of = |z: f64| toward * (surface_z - z);
    let (d0, d1) = (depth_of(lo), depth_of(hi));
    let depths = (d0.min(d1).max(0.0), d0.max(d1).max(0.0));
    // the wavenumbers any dye emits at
    let bins = |rev: bool| {
        dyes.iter()
            .filter_map(|d| {
                let v = d.emission.values();
                if rev {
                    v.iter().rposition(|&x| x > 0.0)
                } else {
                    v.iter().position(|&x| x > 0.0)
                }
            })
            .collect::<Vec<_>>()
    };
    let lambda = |b: usize| bin_wavelength(b) * 1e-3;
    let k_of = |l: f64| 2.0 * std::f64::consts::PI * o.immersion_index / l;
    let l_min = bins(false)
        .into_iter()
        .min()
        .map_or(LAMBDA_MIN_NM * 1e-3, lambda);
    let l_max = bins(true).into_iter().max().map_or(l_min, lambda);
    let plan = DepthPsf::plan(psf, mismatch, depths, (k_of(l_max), k_of(l_min)), b_max);
    if plan.work > MAX_TABLE_WORK {
        return Err(err(
            "objective.design",
            format!(
                "the aberrated {} PSF needs {} × {} tables (depths {:.1}–{:.1} µm below the \
                 coverslip) of up to {} planes and {} radii ({:.1e} multiply-adds, at most \
                 {MAX_TABLE_WORK:.0e}): image a thinner range of depths, use a thinner \
                 sheet, or a smaller mismatch",
                psf.name(),
                plan.depth.n,
                plan.k.n,
                depths.0,
                depths.1,
                plan.planes,
                plan.radii,
                plan.work,
            ),
        ));
    }
    Ok(DepthSetup {
        mismatch,
        plan,
        surface_z,
        toward,
    })
}

/// The block's x-range and a voxel either side, µm: where a sheet is read.
fn block_x_range(spec: &JobSpec) -> (f64, f64) {
    let s = &spec.specimen;
    let x0 = crate::specimen::block_origin(s)[0] - s.voxel_size_um;
    (x0, x0 + s.size_um[0] + 2.0 * s.voxel_size_um)
}

/// The largest |z − z_f| an emitter can have: the sheet's half-support over the block's x
/// (the widest of the channels' sheets) plus the focus offset, µm.
fn defocus_reach(spec: &JobSpec, objective: &Objective, channels: &[Channel]) -> f64 {
    let (x0, x1) = block_x_range(spec);
    let h = channels
        .iter()
        .map(|c| c.sheet.max_half_support(x0, x1))
        .fold(0.0, f64::max);
    h + objective.focus_offset_um.abs()
}

/// b_max = k_max · |Δz|_max, k_max = 2πn/λ_min over the wavelengths any dye emits at
/// (docs/physics.md, eq. (77)), with one voxel's depth of margin.
fn psf_reach(spec: &JobSpec, objective: &Objective, dyes: &[Dye], channels: &[Channel]) -> f64 {
    let lambda_min = dyes
        .iter()
        .filter_map(|d| d.emission.values().iter().position(|&v| v > 0.0))
        .min()
        .map(bin_wavelength)
        .unwrap_or(LAMBDA_MIN_NM);
    let k_max = 2.0 * std::f64::consts::PI * objective.immersion_index / (lambda_min * 1e-3);
    k_max * (defocus_reach(spec, objective, channels) + spec.specimen.voxel_size_um)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spec_without_its_defaults_filled_is_a_build_error_naming_the_path() {
        let doc = serde_json::json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [8, 8, 8], "objects": [
                { "type": "box", "center_um": [0, 0, 0], "size_um": [2, 2, 2], "dye": "EGFP", "concentration_uM": 1 }
            ] },
            "sheet": { "profile": "gaussian", "thickness_um": 3 },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        });
        let data = DataDir::confined(".");
        let mut spec = crate::spec::parse(&doc.to_string()).unwrap_or_else(|e| panic!("{e}"));
        let e = build(&spec, &data, u64::MAX).err().map(|e| e.path);
        assert_eq!(e.as_deref(), Some("sheet.waist_x_um"));
        spec.sheet.waist_x_um = Some(0.0);
        let e = build(&spec, &data, u64::MAX).err().map(|e| e.path);
        assert_eq!(e.as_deref(), Some("sheet.height_um"));
        spec.fill_defaults();
        assert!(build(&spec, &data, u64::MAX).is_ok());
    }
}
