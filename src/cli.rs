//! Command-line interface (placeholder: the pipeline-core work replaces it).

/// Entry point of the `repro` binary; returns the process exit status.
pub fn main() -> i32 {
    eprintln!("repro: not implemented yet");
    1
}
