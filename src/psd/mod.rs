//! Particle-size distributions fitted to volume-weighted Mastersizer quantiles
//! (paper Table 3, Fig. 9), and number-weighted particle sets drawn from them.
//!
//! - [`family`]: parametric volume distributions (log-normal, Rosin–Rammler,
//!   two-piece log-normal) and their fit to D10/D50/D90.
//! - [`sampler`]: number-weighted inverse-transform sampling with optional
//!   size cut-offs, reporting the volume and number they drop.
//! - [`weighting`]: number ↔ volume conversion and volume-weighted quantiles of a sample.
//!
//! No file paths, no pipeline types: the `psd` stage glue does I/O.

pub mod family;
pub mod normal;
pub mod sampler;
pub mod weighting;

pub use family::{Family, FitError, VolumeDistribution};
pub use sampler::{NumberSampler, SamplerSettings, Truncation};
pub use weighting::{number_to_volume, volume_quantiles, volume_to_number, volume_weights, weighted_quantiles};
