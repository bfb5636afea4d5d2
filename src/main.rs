//! The `repro` binary: a thin shell over [`repro::cli`].
fn main() {
    std::process::exit(repro::cli::main());
}
