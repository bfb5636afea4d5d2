//! Stage glue: each file turns one stage's parameters into calls of the
//! physics and statistics modules and writes that stage's outputs. The
//! physics modules know nothing of these.

pub mod audit;
pub mod deposition;
pub mod incline;
pub mod psd;
pub mod report;
pub mod restitution;
pub mod stability;

use crate::pipeline::Stage;

/// Every stage the binary knows, in no particular order (`pipeline.toml`
/// declares which run and in what DAG).
pub fn registry() -> Vec<Box<dyn Stage>> {
    vec![
        Box::new(psd::Psd),
        Box::new(incline::Incline),
        Box::new(restitution::Restitution),
        Box::new(audit::Audit),
        Box::new(stability::Stability),
        Box::new(deposition::Deposition),
        Box::new(report::Report),
    ]
}
