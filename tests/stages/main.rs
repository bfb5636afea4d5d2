//! The stages' glue, the studies and the report: each stage on toy or quick inputs, the report's formatting and figures.
//!
//! One test crate per area (each links the library once); one module per subject.

#[path = "../common/mod.rs"]
mod common;

mod audit;
mod cost_limits;
mod fidelity;
mod fidelity_ladder;
mod incline;
mod plots_svg;
mod psd;
mod report;
mod report_findings;
mod report_format;
mod restitution;
mod stability;
mod stability_fem;
mod stability_studies;
