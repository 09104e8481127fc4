//! [`ReadError`]: why a recording cannot be read. Every variant names the
//! file, so a message alone tells the user which input to fix; callers with
//! their own error type (`vbi info`, `vbi diff`) convert it variant by variant.

use std::path::PathBuf;

/// Everything that can go wrong while opening or streaming a recording.
/// Bad input is always one of these, never a panic.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened.
    #[error("cannot open {}: {source}", path.display())]
    Open {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A device, pipe or directory: it may never end (`/dev/zero`), so it is
    /// refused unread.
    #[error("{} is not a regular file (a device, pipe or directory): give a recording file", path.display())]
    NotRegular {
        /// The path.
        path: PathBuf,
    },
    /// The file does not start with the MCAP magic bytes.
    #[error("{} is not an MCAP file (it does not start with the MCAP magic bytes)", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// The file starts like an MCAP file but has no footer and end magic:
    /// the writer did not finish, or the file was cut.
    #[error("{} is a truncated MCAP file ({size} bytes, no footer or end magic)", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Its size \[bytes\].
        size: u64,
    },
    /// A record of the file is damaged (bad length, CRC, index or encoding).
    #[error("{} is a corrupt MCAP file: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the byte offset where known.
        reason: String,
    },
    /// An unchunked file whose messages are not in log-time order, so they
    /// cannot be streamed in order.
    #[error("{}: the message on {topic} at {log_time_ns} ns is out of log-time order", path.display())]
    Order {
        /// The file.
        path: PathBuf,
        /// The channel's topic.
        topic: String,
        /// The first log time found out of order \[ns\].
        log_time_ns: u64,
    },
}
