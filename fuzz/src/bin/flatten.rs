//! AFL++ target `flatten` (see `fuzz/README.md` and `vbi_fuzz::flatten`).

fn main() {
    afl::fuzz!(|data: &[u8]| {
        vbi_fuzz::flatten(data);
    });
}
