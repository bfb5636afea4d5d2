//! The calibration chain's shared model (pb → bbd → ga → aor_verify, bulk_density,
//! fidelity): what the stages of the chain exchange and compute with, apart from the
//! stages themselves.
//!
//! - [`model`]: [`DemModel`], the one DEM model of the chain, and `model.json`
//!   ([`ModelFile`]) with the measured inputs it was built from.
//! - [`factors`]: Table 2's factors and their mapping onto the contact table.
//! - [`aor_case`]: the AOR case ([`AorCase`]) and batches of them ([`run_cases`]).
//! - [`replicates`]: the seeds rule of the DOE stages (seeds per design point, common
//!   random numbers).

pub mod aor_case;
pub mod factors;
pub mod model;
pub mod replicates;

pub use aor_case::{
    announce, aor_value, check_cost, check_cost_as, directions, estimated_seconds, finite_records, run_cases,
    run_design, AorCase, AorCaseInput, Case, Design, MODEL_SOURCE,
};
pub use factors::{
    choose_bbd_factors, contact_table, factor_values, fixed_value, read_factors, Factor, FactorKind,
    MAX_ROLLING_FRICTION, MAX_SURFACE_ENERGY,
};
pub use model::{read_pair_column, DemModel, ModelFile, ModelInputs};
