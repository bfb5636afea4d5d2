//! The content-hashed DAG of stages: definitions, keys, store, execution, records.
//!
//! A stage is a [`Stage`] implementation registered in [`crate::stages::registry`]
//! and declared in `pipeline.toml`; its parameters live in `stages/<name>.toml`,
//! overridden per profile by `[profile.<p>.<name>]` tables in `pipeline.toml`.

pub mod code_version;
pub mod records;
pub mod stage;

pub use records::{AuditRecord, AuditStatus, VerifyRecord};
pub use stage::{Params, Stage, StageContext};
