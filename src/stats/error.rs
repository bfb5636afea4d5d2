//! Errors of the statistics routines.

use thiserror::Error;

/// Why a fit or an ANOVA could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StatsError {
    /// Fewer runs than model parameters: the model cannot be estimated.
    #[error("too few runs for the model: {runs} runs but {params} parameters (need at least {params})")]
    TooFewRuns {
        /// Number of observations.
        runs: usize,
        /// Number of model parameters (columns of the design matrix).
        params: usize,
    },
    /// The design matrix is rank deficient: some terms are aliased (confounded).
    #[error("singular design: rank {rank} < {params} parameters (aliased terms; change the design or the model)")]
    Singular {
        /// Numerical rank found.
        rank: usize,
        /// Number of model parameters.
        params: usize,
    },
    /// Inconsistent input sizes.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A non-finite value in the inputs.
    #[error("non-finite value in {0}")]
    NonFinite(String),
}
