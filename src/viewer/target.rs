//! Where a Rerun stream goes: `save:PATH.rrd`, `spawn` (a viewer started from
//! the `rerun` executable on PATH) or `connect[=URL]` (a running viewer).

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use thiserror::Error;

/// Default gRPC address of a local Rerun viewer (`rerun` listens there).
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// The destination of a Rerun stream.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RerunTarget {
    /// Write an `.rrd` file.
    Save(PathBuf),
    /// Start a viewer and stream to it.
    Spawn,
    /// Stream to a running viewer at this gRPC URL.
    Connect(String),
}

/// A `--rerun` value that names no target.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum TargetError {
    /// Neither `save:PATH`, `spawn` nor `connect[=URL]`.
    #[error("`{0}`: expected save:PATH.rrd, spawn, or connect[=URL] (default URL {DEFAULT_CONNECT_URL})")]
    Unknown(String),
    /// `save:` without a path.
    #[error("`save:` needs a file, e.g. save:recordings/run.rrd")]
    NoPath,
    /// A save path that does not end in `.rrd`.
    #[error(
        "`{0}`: a Rerun recording must end in .rrd (the viewer and `rerun rrd verify` go by it)"
    )]
    NotRrd(String),
}

impl FromStr for RerunTarget {
    type Err = TargetError;

    fn from_str(text: &str) -> Result<Self, TargetError> {
        let text = text.trim();
        if let Some(path) = text.strip_prefix("save:") {
            if path.is_empty() {
                return Err(TargetError::NoPath);
            }
            if !path.ends_with(".rrd") {
                return Err(TargetError::NotRrd(path.to_owned()));
            }
            return Ok(Self::Save(PathBuf::from(path)));
        }
        match text {
            "spawn" => Ok(Self::Spawn),
            "connect" => Ok(Self::Connect(DEFAULT_CONNECT_URL.to_owned())),
            _ => match text.strip_prefix("connect=") {
                Some(url) if !url.is_empty() => Ok(Self::Connect(url.to_owned())),
                _ => Err(TargetError::Unknown(text.to_owned())),
            },
        }
    }
}

impl fmt::Display for RerunTarget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Save(p) => write!(f, "save:{}", p.display()),
            Self::Spawn => f.write_str("spawn"),
            Self::Connect(url) => write!(f, "connect={url}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_parse_and_print_back() {
        for text in [
            "save:out/run.rrd",
            "spawn",
            "connect=rerun+http://10.0.0.2:9876/proxy",
        ] {
            let t: RerunTarget = text.parse().unwrap();
            assert_eq!(t.to_string(), text);
        }
        assert_eq!(
            "connect".parse::<RerunTarget>(),
            Ok(RerunTarget::Connect(DEFAULT_CONNECT_URL.into()))
        );
        assert_eq!("save:".parse::<RerunTarget>(), Err(TargetError::NoPath));
        assert!(matches!(
            "save:a.mcap".parse::<RerunTarget>(),
            Err(TargetError::NotRrd(_))
        ));
        assert!(matches!(
            "view".parse::<RerunTarget>(),
            Err(TargetError::Unknown(_))
        ));
        assert!(matches!(
            "connect=".parse::<RerunTarget>(),
            Err(TargetError::Unknown(_))
        ));
    }
}
