//! The physics of docs/physics.md: units, spectra, dyes, the light sheet, the objective, the
//! detection path's filters, the camera models, and photon transport in a scattering
//! medium.

pub mod bessel_sheet;
pub mod boundary;
pub mod dye;
pub mod filter;
pub mod index_mismatch;
pub mod noise;
pub mod objective;
pub mod photon_transfer;
pub mod photophysics;
pub mod psf;
pub mod psf_depth;
pub mod sensor_maps;
pub mod sheet;
pub mod spectrum;
pub mod transport;
pub mod units;
pub mod variates;
