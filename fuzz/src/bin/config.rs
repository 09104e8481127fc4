//! AFL++ target `config` (see `fuzz/README.md` and `vbi_fuzz::config`).

fn main() {
    afl::fuzz!(|data: &[u8]| {
        vbi_fuzz::config(data);
    });
}
