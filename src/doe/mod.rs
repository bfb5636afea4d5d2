//! Design of experiments: Plackett–Burman and Box–Behnken designs, factor coding (Eq. 23),
//! response-surface fits.
//!
//! - [`coding`]: factor ranges and the coding `X = (x - x0)/Δx` of Eq. 23, validated parameters.
//! - [`mod@plackett_burman`]: cyclic Plackett–Burman screening designs (N = 8, 12, 16, 20, 24),
//!   dummy columns, orthogonality checks, main-effect ANOVA with the dummies as error.
//! - [`mod@box_behnken`]: Box–Behnken designs for 3–5 factors with a configurable number of centre points.
//! - [`params`]: validated parameter structs for the PB and BBD stages.
//! - [`response_surface`]: full quadratic fit, backward elimination to a reduced model, the model
//!   printed in coded and actual units (the forms of Eqs. 26 and 25), checked prediction.

pub mod box_behnken;
pub mod coding;
pub mod params;
pub mod plackett_burman;
pub mod response_surface;

pub use box_behnken::box_behnken;
pub use coding::{FactorRange, Factors};
pub use params::{BoxBehnkenParams, PlackettBurmanParams};
pub use plackett_burman::{plackett_burman, PbDesign};
pub use response_surface::ResponseSurface;
