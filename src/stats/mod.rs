//! Statistics: least squares, ANOVA, F-distribution p-values.
//!
//! - [`terms`]: polynomial model terms (intercept, main effects, interactions, squares) and their design matrix.
//! - [`least_squares`]: rank-checked least squares by Householder QR (never the normal equations).
//! - [`mod@anova`]: Design-Expert style ANOVA with Type III (partial) sums of squares, R², adjusted and
//!   predicted R² (PRESS), adequate precision, lack of fit and pure error.
//! - [`fdist`]: F-distribution upper tail (statrs `FisherSnedecor::sf`).
//! - [`elimination`]: backward elimination of insignificant terms, optionally hierarchical.
//!
//! Nothing here knows about the pipeline, files or the paper.

pub mod anova;
pub mod elimination;
pub mod error;
pub mod fdist;
pub mod least_squares;
pub mod terms;

pub use anova::{anova, Anova, AnovaRow};
pub use elimination::{backward_eliminate, Elimination, EliminationStep};
pub use error::StatsError;
pub use fdist::f_sf;
pub use least_squares::{fit, LeastSquares};
pub use terms::{design_matrix, Term};
