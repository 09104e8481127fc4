//! What every benchmark shares: its command-line arguments without the
//! `--bench` flag that `cargo bench` appends to a `harness = false` target.

/// The arguments after the program name, minus cargo's `--bench`.
pub fn args() -> Vec<String> {
    std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect()
}
