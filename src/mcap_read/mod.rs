//! Reading MCAP recordings, the one reader of the crate: `vbi info`
//! ([`crate::record::inspect()`]), `vbi diff`, `vbi replay`, `vbi plot`,
//! `vbi spectrum`, `vbi recover` and the golden tests all read through it.
//!
//! Nothing here trusts the file: the footer, the summary section and every
//! index are bounds-checked against the file size before use, the summary's
//! CRC is checked, chunks are decompressed into buffers that grow with the
//! real output and their CRCs are checked, and every record length is
//! checked against the space left. A missing, non-MCAP, truncated or corrupt
//! file is a [`ReadError`] naming it, never a panic or an abort on a huge
//! allocation.
//!
//! - [`recording`]: [`Recording`], what a file holds (header, schemas,
//!   channels, counts, time span, metadata, attachments), from its summary
//!   (parsed by the mcap crate's sans-I/O summary reader) or, without a
//!   sound one, from one pass over its data section.
//! - `contents`: the plain values a recording holds ([`SchemaRecord`],
//!   [`ChannelInfo`], [`AttachmentInfo`], [`Header`], [`IndexSource`]).
//! - [`stream`]: [`MessageStream`], the messages in log-time order, one
//!   chunk in memory at a time.
//! - [`records`]: bounded raw record reading ([`next_record`] for a file
//!   cut short, as `vbi recover` reads one) and [`chunk_content`].
//!
//! A module of its own, at the top, because both [`crate::record`] (info,
//! recover) and [`crate::replay`] read recordings and neither should depend
//! on the other to do it; it depends on nothing else in the crate.
//!
//! Not for: decoding message contents ([`crate::replay::flatten`]) or
//! writing recordings ([`crate::record`]).

mod contents;
mod error;
pub mod recording;
pub mod records;
pub mod stream;

pub use contents::{Attachment, AttachmentInfo, ChannelInfo, Header, IndexSource, SchemaRecord};
pub use error::ReadError;
pub use recording::Recording;
pub use records::{chunk_content, next_record};
pub use stream::{MessageRef, MessageStream};
