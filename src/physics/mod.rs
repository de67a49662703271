//! The physics of docs/physics.md: units, spectra, dyes, the light sheet, the objective, the
//! detection path's filters and the camera models.

pub mod dye;
pub mod filter;
pub mod noise;
pub mod objective;
pub mod photon_transfer;
pub mod sensor_maps;
pub mod sheet;
pub mod spectrum;
pub mod units;
pub mod variates;
