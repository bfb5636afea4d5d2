//! A real-coded genetic algorithm for bound-constrained minimisation (used for
//! Eq. 27 / Table 10), modelled on MATLAB's `ga` (the paper's tool).
//!
//! - [`params`]: [`GaParams`], every knob with its default and provenance.
//! - [`minimize`](mod@minimize): one seeded, deterministic run → [`GaResult`].
//! - [`multi`]: many seeds → [`SolutionSet`] with per-variable [`Spread`]
//!   (the non-uniqueness of a one-equation, many-unknown target).
//! - [`figure`]: solutions on pairs of variables, and convergence curves.

pub mod figure;
pub mod minimize;
pub mod multi;
pub mod params;

pub use figure::solution_figure;
pub use minimize::{minimize, GaResult, StopReason};
pub use multi::{minimize_many, spread, SolutionSet, Spread};
pub use params::{Crossover, GaParams, ResolvedSizes};
