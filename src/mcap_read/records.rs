//! Bounded reading of raw MCAP records: every length taken from the file is
//! checked against the bytes that are really there before anything is
//! allocated, and chunks are decompressed into buffers that grow with the
//! real output, so damaged input is an error, never an abort.

use std::borrow::Cow;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};

use mcap::McapError;

/// Opcode and record length before every record body \[bytes\].
pub const RECORD_PREFIX_LEN: usize = 1 + 8;

/// The next record at byte `at` of a stream (opcode and body), `None` at a
/// clean end of file, or why it cannot be read whole. The body's length is
/// checked against the bytes left in the file (`total`) before anything is
/// allocated.
///
/// # Errors
/// A sentence naming the byte offset: a read failure, or a record cut short.
pub fn next_record(
    reader: &mut impl Read,
    at: u64,
    total: u64,
) -> Result<Option<(u8, Vec<u8>)>, String> {
    let mut head = [0u8; RECORD_PREFIX_LEN];
    let got = read_up_to(reader, &mut head).map_err(|e| format!("cannot read byte {at}: {e}"))?;
    if got == 0 {
        return Ok(None);
    }
    if got < head.len() {
        return Err(format!("record cut short at byte {at}"));
    }
    let len = le_u64(&head[1..]);
    let left = total.saturating_sub(at.saturating_add(RECORD_PREFIX_LEN as u64));
    if len > left {
        return Err(format!(
            "record cut short at byte {at} (it says {len} bytes, {left} are left)"
        ));
    }
    let mut body = Vec::new();
    reader
        .take(len)
        .read_to_end(&mut body)
        .map_err(|e| format!("cannot read byte {at}: {e}"))?;
    if (body.len() as u64) < len {
        return Err(format!("record cut short at byte {at}"));
    }
    Ok(Some((head[0], body)))
}

/// Why [`for_each_record`] stopped.
pub enum RecordsError<E> {
    /// The record at this offset claims more bytes than are left.
    Overrun {
        /// Offset of the record in the buffer \[bytes\].
        offset: usize,
    },
    /// The callback's error.
    Inner(E),
}

/// Calls `f(offset, opcode, body)` for every record of `buf` (records laid
/// end to end, no magic), checking each length against the bytes left.
///
/// # Errors
/// [`RecordsError::Overrun`] for a record longer than the rest of `buf`,
/// [`RecordsError::Inner`] for the callback's error.
pub fn for_each_record<E>(
    buf: &[u8],
    mut f: impl FnMut(usize, u8, &[u8]) -> Result<(), E>,
) -> Result<(), RecordsError<E>> {
    let mut at = 0usize;
    while at < buf.len() {
        let overrun = RecordsError::Overrun { offset: at };
        let Some(prefix) = buf.get(at..at + RECORD_PREFIX_LEN) else {
            return Err(overrun);
        };
        let Ok(length) = usize::try_from(le_u64(&prefix[1..])) else {
            return Err(overrun);
        };
        let start = at + RECORD_PREFIX_LEN;
        let Some(body) = start
            .checked_add(length)
            .and_then(|end| buf.get(start..end))
        else {
            return Err(overrun);
        };
        f(at, prefix[0], body).map_err(RecordsError::Inner)?;
        at = start + length;
    }
    Ok(())
}

/// The uncompressed records of a chunk, CRC-checked when the writer stored
/// a CRC. Decompression grows its buffer with the real output (at most the
/// declared size + 1 byte), so a damaged size field yields an error instead
/// of a huge up-front allocation that would abort the process. (The mcap
/// crate's decompressors size their output from that field, hence this.)
///
/// # Errors
/// A decompression failure, a size that disagrees with the header, a CRC
/// mismatch, or an unknown compression.
pub fn chunk_content<'a>(
    header: &mcap::records::ChunkHeader,
    data: &'a [u8],
) -> Result<Cow<'a, [u8]>, McapError> {
    let bound = header.uncompressed_size.saturating_add(1);
    let content: Cow<'a, [u8]> = match header.compression.as_str() {
        "" => Cow::Borrowed(data),
        "zstd" => {
            let mut out = Vec::new();
            zstd::stream::read::Decoder::new(data)?
                .take(bound)
                .read_to_end(&mut out)?;
            Cow::Owned(out)
        }
        "lz4" => {
            let mut out = Vec::new();
            lz4::Decoder::new(data)?.take(bound).read_to_end(&mut out)?;
            Cow::Owned(out)
        }
        other => return Err(McapError::UnsupportedCompression(other.to_owned())),
    };
    if content.len() as u64 != header.uncompressed_size {
        return Err(McapError::DecompressionError(format!(
            "chunk holds {} bytes, its header says {}",
            content.len(),
            header.uncompressed_size
        )));
    }
    if header.uncompressed_crc != 0 {
        let calculated = crc32fast::hash(&content);
        if calculated != header.uncompressed_crc {
            return Err(McapError::BadChunkCrc {
                saved: header.uncompressed_crc,
                calculated,
            });
        }
    }
    Ok(content)
}

/// An mcap error with its cause (its `Io` variant alone says only "I/O error").
pub fn with_source(e: &McapError) -> String {
    match std::error::Error::source(e) {
        Some(source) => format!("{e}: {source}"),
        None => e.to_string(),
    }
}

/// `length` bytes from `offset` (the caller has checked they are in the file).
pub(super) fn read_range(file: &mut File, offset: u64, length: u64) -> std::io::Result<Vec<u8>> {
    file.seek(SeekFrom::Start(offset))?;
    let mut buf = Vec::new();
    file.take(length).read_to_end(&mut buf)?;
    if buf.len() as u64 != length {
        return Err(std::io::Error::new(
            std::io::ErrorKind::UnexpectedEof,
            format!("the file ends inside bytes {offset}..+{length}"),
        ));
    }
    Ok(buf)
}

/// Reads until `buf` is full or the input ends; the number of bytes read.
pub(super) fn read_up_to(reader: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match reader.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

/// The little-endian `u64` at the start of `b` (at least 8 bytes).
pub(super) fn le_u64(b: &[u8]) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[..8]);
    u64::from_le_bytes(a)
}

/// The little-endian `u32` at the start of `b` (at least 4 bytes).
pub(super) fn le_u32(b: &[u8]) -> u32 {
    let mut a = [0u8; 4];
    a.copy_from_slice(&b[..4]);
    u32::from_le_bytes(a)
}
