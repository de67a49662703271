//! Photon transport in a scattering, absorbing medium (docs/physics.md §14): the pieces a
//! Monte Carlo random walk is made of, as plain functions over `f64` and glam vectors, with
//! every random number drawn from a stream the caller owns (so a photon's numbers can be
//! keyed by its index, and results do not depend on threads).
//!
//! - [`phase`]: the Henyey–Greenstein phase function, its exact inverse-CDF sampling and
//!   the turn of a direction by a sampled deflection, eqs. (53)–(56).
//! - [`fresnel`]: unpolarised Fresnel reflectance, Snell refraction, mirror reflection and
//!   total internal reflection, eqs. (59)–(60).
//! - [`walk`]: the [`Medium`](walk::Medium), the [`Photon`](walk::Photon) and the
//!   step–collide–scatter loop over any [`Boundary`](walk::Boundary), with analog
//!   absorption and an optional time gate, eqs. (57)–(58), (64).
//! - [`slab`]: a plane-parallel slab between two half-spaces, collimated normal incidence
//!   (`lsfm slab`), and its photon's outcome.
//! - [`cube`]: a homogeneous box with index-matched faces (`lsfm bench-transport`).
//! - [`tally`]: counts turned into fractions with their standard errors, eq. (61).

pub mod cube;
pub mod fresnel;
pub mod phase;
pub mod slab;
pub mod tally;
pub mod walk;
