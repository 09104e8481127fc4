//! What a recording holds, as plain values: schema and channel records,
//! attachments, the header, and where the figures came from. Shared by
//! [`super::recording`] (which fills them) and [`super::stream`] (whose
//! linear pass collects them).

use serde::Serialize;

/// A schema record of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SchemaRecord {
    /// Schema name; for protobuf, the message type's full name.
    pub name: String,
    /// Schema encoding, e.g. `protobuf`, `jsonschema`.
    pub encoding: String,
    /// Schema data; for protobuf, a binary `FileDescriptorSet`.
    pub data: Vec<u8>,
}

/// One channel of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInfo {
    /// MCAP channel id.
    pub id: u16,
    /// Topic, e.g. `/bridge/midspan`.
    pub topic: String,
    /// Id of the channel's schema record (0: schemaless).
    pub schema_id: u16,
    /// Message encoding, e.g. `protobuf`.
    pub message_encoding: String,
    /// Number of messages on the channel.
    pub message_count: u64,
}

/// One attachment of a recording.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct AttachmentInfo {
    /// Attachment name, e.g. `config.toml`.
    pub name: String,
    /// MIME type, e.g. `application/toml`.
    pub media_type: String,
    /// Size of the attached data \[bytes\].
    pub size_bytes: u64,
}

/// An attachment with its data.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Attachment {
    /// Attachment name, e.g. `config.toml`.
    pub name: String,
    /// MIME type, e.g. `application/toml`.
    pub media_type: String,
    /// The attached bytes.
    pub data: Vec<u8>,
}

/// Where a [`Recording`] took its figures from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IndexSource {
    /// The MCAP summary section (statistics, channel and chunk indexes).
    Summary,
    /// A linear scan of every record (file without a usable summary).
    LinearScan,
}

/// The MCAP header record's fields.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Header {
    /// Which writer made the file, e.g. `vbi/0.1.0`.
    pub library: String,
    /// The profile (empty for vbi).
    pub profile: String,
}
