//! The fuzz targets: each takes arbitrary bytes and drives one reader of
//! untrusted input through vbi's public library API. A target returns
//! normally for every input; a panic, an abort, a hang or a runaway
//! allocation is a bug. The AFL++ binaries in `src/bin/` and the regression
//! test `tests/all/gate.rs` (which replays every crash input found) share
//! this file.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use prost_reflect::MessageDescriptor;

use vbi::mcap_read::{Recording, SchemaRecord};
use vbi::replay::flatten::{message_descriptor, FieldTable, Flattener};
use vbi::replay::DiffOptions;

/// Message types the `flatten` target decodes, chosen by the first byte.
pub const MESSAGE_TYPES: [(&str, bool); 9] = [
    ("vbi.RunSummary", false),
    ("vbi.VehicleState", false),
    ("vbi.WheelContacts", false),
    ("vbi.DeckProbes", false),
    ("vbi.ModalState", false),
    ("vbi.MidspanDeflection", false),
    ("vbi.SolverIterations", false),
    ("foxglove.FrameTransform", true),
    ("foxglove.SceneUpdate", true),
];

/// Separator between the TOML text and the `--set` arguments of a
/// `config` input (one argument a line after it).
pub const SET_SEPARATOR: u8 = 0;

/// `config`: the bytes before the first NUL are a config file, the lines
/// after it `--set KEY=VALUE` arguments; the config is loaded, overridden
/// and validated whole (bounds and the memory estimate included, against
/// a 256 MiB limit), as `vbi run` does before it builds anything.
pub fn config(data: &[u8]) {
    let (text, sets) = match data.iter().position(|&b| b == SET_SEPARATOR) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let Ok(text) = std::str::from_utf8(text) else {
        return;
    };
    let sets: Vec<String> = String::from_utf8_lossy(sets)
        .lines()
        .map(str::to_owned)
        .collect();
    let path = Path::new("fuzz.toml");
    if let Ok(loaded) = vbi::config::load::parse(path, text.to_owned(), &sets) {
        let _ = vbi::config::validate::validate(&loaded, 256 << 20);
    }
}

/// `mcap`: the bytes are written to `scratch` and read as a recording the
/// way `vbi info`, `vbi diff` and `vbi replay` read one: the inspection of
/// `info`, then every message streamed and every protobuf channel decoded
/// and flattened by a self-diff.
pub fn mcap(data: &[u8], scratch: &Path) {
    if std::fs::write(scratch, data).is_err() {
        return;
    }
    let _ = vbi::record::inspect(scratch);
    if let Ok(rec) = Recording::open(scratch) {
        if let Ok(mut stream) = rec.messages(None) {
            let mut n = 0u64;
            while let Ok(Some(_)) = stream.next_message() {
                n += 1;
            }
            std::hint::black_box(n);
        }
        let _ = vbi::replay::diff(scratch, scratch, &DiffOptions::default());
    }
}

/// A scratch file of this process for [`mcap`] (in `/dev/shm` when there is one).
pub fn scratch_file(tag: &str) -> PathBuf {
    let dir = Path::new("/dev/shm");
    let dir = if dir.is_dir() {
        dir.to_path_buf()
    } else {
        std::env::temp_dir()
    };
    dir.join(format!("vbi-fuzz-{tag}-{}.mcap", std::process::id()))
}

/// `flatten`: the first byte picks a message type of vbi's schemas, the
/// rest is decoded as that type and flattened as `vbi diff` does.
pub fn flatten(data: &[u8]) {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let Some(descriptor) = descriptors()
        .get(usize::from(pick) % MESSAGE_TYPES.len())
        .cloned()
        .flatten()
    else {
        return;
    };
    let mut table = FieldTable::new(Vec::new());
    let mut flattener = Flattener::new(descriptor, usize::from(pick & 1), pick & 2 != 0);
    // Twice: the second pass takes the known-shape path.
    for _ in 0..2 {
        if let Ok(row) = flattener.flatten(bytes, &mut table) {
            std::hint::black_box((row, flattener.texts(), flattener.identity()));
        }
    }
}

/// The descriptors of [`MESSAGE_TYPES`], decoded once (the schema records
/// `vbi diff` reads are decoded the same way, by `message_descriptor`).
fn descriptors() -> &'static [Option<MessageDescriptor>] {
    static DESCRIPTORS: OnceLock<Vec<Option<MessageDescriptor>>> = OnceLock::new();
    DESCRIPTORS.get_or_init(|| {
        MESSAGE_TYPES
            .iter()
            .map(|(name, foxglove)| {
                let set = if *foxglove {
                    vbi::record::proto::FOXGLOVE_DESCRIPTOR_SET
                } else {
                    vbi::record::proto::FILE_DESCRIPTOR_SET
                };
                let schema = SchemaRecord {
                    name: (*name).to_owned(),
                    encoding: "protobuf".to_owned(),
                    data: set.to_vec(),
                };
                message_descriptor(&schema).ok()
            })
            .collect()
    })
}
