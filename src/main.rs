//! The `repro` binary: a thin shell over [`repro::cli`].
fn main() {
    // Piped into `head` or `less`, a Unix command ends quietly when its reader goes away.
    // Rust's runtime ignores SIGPIPE, so `println!` would panic on the broken pipe instead;
    // restore the default action (terminate) in the binary only.
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any other thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(repro::cli::main());
}
