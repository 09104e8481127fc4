//! The typed channels: prost types generated from `schemas/vbi/*.proto` by
//! `build.rs`, the Foxglove scene types of `schemas/foxglove/*.proto` in
//! [`foxglove`], and the encoded `FileDescriptorSet` every MCAP schema record
//! carries. Field units are documented in the schemas (and so on each field).
//!
//! Not for: writing or reading files (see [`super::mcap_sink`], [`super::inspect`](mod@super::inspect)).

// Generated code: prost emits the schema comments verbatim as doc comments.
mod generated {
    include!(concat!(env!("OUT_DIR"), "/vbi.rs"));
}

pub use generated::*;

/// Foxglove's well-known message types (`foxglove.SceneUpdate`,
/// `foxglove.FrameTransform` and their parts), generated from the vendored
/// schemas in `schemas/foxglove/`; timestamps are `prost_types` ones.
#[allow(missing_docs)]
pub mod foxglove {
    include!(concat!(env!("OUT_DIR"), "/foxglove.rs"));
}

/// Encoded `google.protobuf.FileDescriptorSet` of every `vbi` schema file and
/// its imports (with source info, so field comments and units are in every
/// recording). Each MCAP schema record holds the part of it that its message
/// type needs ([`DescriptorIndex::schema_for`]).
pub const FILE_DESCRIPTOR_SET: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/vbi_descriptor.bin"));

/// Encoded `google.protobuf.FileDescriptorSet` of the vendored Foxglove
/// schemas (`schemas/foxglove/`) and their imports
/// (`google/protobuf/timestamp.proto`, `duration.proto`).
pub const FOXGLOVE_DESCRIPTOR_SET: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/foxglove_descriptor.bin"));

/// The message types of a `FileDescriptorSet`, and for each the minimal
/// set an MCAP schema record needs (the file that defines it plus its
/// transitive imports, imports first).
#[derive(Debug, Clone)]
pub struct DescriptorIndex {
    files: Vec<prost_types::FileDescriptorProto>,
    /// (full message name, index into `files`), sorted by name.
    messages: Vec<(String, usize)>,
}

impl DescriptorIndex {
    /// Index of every schema a vbi recording may carry: the vbi schemas,
    /// [`FILE_DESCRIPTOR_SET`], and the Foxglove scene schemas,
    /// [`FOXGLOVE_DESCRIPTOR_SET`].
    ///
    /// # Errors
    /// Only if the embedded bytes are damaged (a build bug).
    pub fn vbi() -> Result<Self, prost::DecodeError> {
        Self::decode_sets(&[FILE_DESCRIPTOR_SET, FOXGLOVE_DESCRIPTOR_SET])
    }

    /// Index of a binary `FileDescriptorSet`.
    ///
    /// # Errors
    /// The bytes are not a `FileDescriptorSet`.
    pub fn decode(descriptor_set: &[u8]) -> Result<Self, prost::DecodeError> {
        Self::decode_sets(&[descriptor_set])
    }

    /// Index of several binary `FileDescriptorSet`s taken as one (a file
    /// present in more than one is kept once, from the first).
    ///
    /// # Errors
    /// One of them is not a `FileDescriptorSet`.
    pub fn decode_sets(descriptor_sets: &[&[u8]]) -> Result<Self, prost::DecodeError> {
        let mut files: Vec<prost_types::FileDescriptorProto> = Vec::new();
        for set in descriptor_sets {
            let fds: prost_types::FileDescriptorSet = prost::Message::decode(*set)?;
            for file in fds.file {
                if !files.iter().any(|f| f.name() == file.name()) {
                    files.push(file);
                }
            }
        }
        let mut messages = Vec::new();
        for (i, file) in files.iter().enumerate() {
            let package = file.package();
            let prefix = if package.is_empty() {
                String::new()
            } else {
                format!("{package}.")
            };
            for message in &file.message_type {
                push_message_names(&prefix, message, i, &mut messages);
            }
        }
        messages.sort();
        Ok(Self { files, messages })
    }

    /// Full names (`package.Message`, nested types included, e.g.
    /// `vbi.WheelContact`) of every message type, sorted.
    pub fn message_names(&self) -> impl Iterator<Item = &str> {
        self.messages.iter().map(|(name, _)| name.as_str())
    }

    /// Whether `full_name` is a message type of the set.
    pub fn contains(&self, full_name: &str) -> bool {
        self.file_of(full_name).is_some()
    }

    /// Encoded `FileDescriptorSet` holding the file that defines
    /// `full_name` and its transitive imports (imports first), or `None` if
    /// the set has no such message.
    pub fn schema_for(&self, full_name: &str) -> Option<Vec<u8>> {
        let file = self.file_of(full_name)?;
        let mut order = Vec::new();
        self.push_with_imports(file, &mut order);
        let subset = prost_types::FileDescriptorSet {
            file: order.into_iter().map(|i| self.files[i].clone()).collect(),
        };
        Some(prost::Message::encode_to_vec(&subset))
    }

    fn file_of(&self, full_name: &str) -> Option<usize> {
        self.messages
            .binary_search_by(|(name, _)| name.as_str().cmp(full_name))
            .ok()
            .map(|i| self.messages[i].1)
    }

    /// Appends `file`'s imports (depth first), then `file`, each once.
    fn push_with_imports(&self, file: usize, order: &mut Vec<usize>) {
        if order.contains(&file) {
            return;
        }
        for import in &self.files[file].dependency {
            // An import missing from the set cannot be added; the reader will say so.
            if let Some(dep) = self.files.iter().position(|f| f.name() == import) {
                self.push_with_imports(dep, order);
            }
        }
        if !order.contains(&file) {
            order.push(file);
        }
    }
}

/// Appends `(prefix + message.name, file)` and, recursively, its nested types.
fn push_message_names(
    prefix: &str,
    message: &prost_types::DescriptorProto,
    file: usize,
    out: &mut Vec<(String, usize)>,
) {
    let full = format!("{prefix}{}", message.name());
    let nested_prefix = format!("{full}.");
    out.push((full, file));
    for nested in &message.nested_type {
        push_message_names(&nested_prefix, nested, file, out);
    }
}

/// Serialises [`RunSummary::status`] (an `i32` on the wire) as its proto enum
/// name (`"COMPLETED"`, …), or the number if it is not a known value.
///
/// # Errors
/// Only those of the serializer.
pub fn serialize_status<S: serde::Serializer>(
    status: &i32,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    match Status::try_from(*status) {
        Ok(known) => serializer.serialize_str(known.as_str_name()),
        Err(_) => serializer.serialize_i32(*status),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_index_lists_every_vbi_message_and_subsets_by_file() {
        let index = DescriptorIndex::vbi().expect("embedded descriptor set");
        let names: Vec<&str> = index
            .message_names()
            .filter(|n| n.starts_with("vbi."))
            .collect();
        assert!(index.contains("foxglove.SceneUpdate"));
        assert!(index.contains("foxglove.FrameTransform"));
        let scene = index.schema_for("foxglove.SceneUpdate").expect("known");
        let scene: prost_types::FileDescriptorSet =
            prost::Message::decode(scene.as_slice()).expect("decodes");
        let scene_files: Vec<&str> = scene.file.iter().map(|f| f.name()).collect();
        // Imports first, each once, ending with the file that defines the type.
        assert_eq!(scene_files.last(), Some(&"foxglove/SceneUpdate.proto"));
        // Every foxglove file but FrameTransform(s), plus duration and timestamp.
        assert_eq!(scene_files.len(), 19, "{scene_files:?}");
        assert!(scene_files.contains(&"google/protobuf/timestamp.proto"));
        assert_eq!(
            names,
            [
                "vbi.DeckProbes",
                "vbi.DeckProbes.ProbesEntry",
                "vbi.MidspanDeflection",
                "vbi.ModalState",
                "vbi.ProbeSample",
                "vbi.RunSummary",
                "vbi.SolverIterations",
                "vbi.TrafficVehicle",
                "vbi.TrafficVehicles",
                "vbi.VehicleState",
                "vbi.WheelContact",
                "vbi.WheelContacts",
            ]
        );
        let schema = index.schema_for("vbi.WheelContacts").expect("known");
        let subset: prost_types::FileDescriptorSet =
            prost::Message::decode(schema.as_slice()).expect("decodes");
        let files: Vec<&str> = subset.file.iter().map(|f| f.name()).collect();
        assert_eq!(files, ["vbi/vehicle.proto"]);
        assert!(index.schema_for("vbi.Nothing").is_none());
        assert!(
            !index.contains("WheelContacts"),
            "names are package-qualified"
        );
    }
}
