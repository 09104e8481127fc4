//! AFL++ target `mcap` (see `fuzz/README.md` and `vbi_fuzz::mcap`).

fn main() {
    let scratch = vbi_fuzz::scratch_file("mcap");
    afl::fuzz!(|data: &[u8]| {
        vbi_fuzz::mcap(data, &scratch);
    });
}
