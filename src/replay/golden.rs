//! The manifest of the golden regression recordings,
//! `recordings/golden/cases.toml`: which config, with which overrides, each
//! golden recording is a run of, and the tolerance a fresh run must meet.
//! `VBI_BLESS=1 cargo test --test all golden::` writes the recordings from it;
//! `tests/all/golden.rs` re-runs each case and compares it with [`super::diff`].
//!
//! ```toml
//! rtol = 1e-9                      # relative to each field's peak (see tolerance)
//! atol = 1e-300
//! [[case]]
//! name = "example1-case1-alpha1"   # → recordings/golden/example1-case1-alpha1.mcap
//! config = "configs/example1-case1.toml"
//! set = ["vehicles.0.alpha=1.0", "solver.record_every=10"]
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::tolerance::{Tolerance, Tolerances};
use super::ReplayError;

/// Path of the manifest relative to the crate root.
pub const MANIFEST: &str = "recordings/golden/cases.toml";

/// One golden recording.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoldenCase {
    /// File stem of the recording in the manifest's directory.
    pub name: String,
    /// Config file, relative to the crate root.
    pub config: PathBuf,
    /// `--set` overrides (`KEY=VALUE`).
    #[serde(default)]
    pub set: Vec<String>,
}

/// The manifest (see the module docs).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoldenManifest {
    /// Relative tolerance of every field, a fraction of its peak \[1\].
    pub rtol: f64,
    /// Absolute tolerance of every field (field unit).
    pub atol: f64,
    /// The cases.
    #[serde(rename = "case")]
    pub cases: Vec<GoldenCase>,
    /// Directory of the manifest, where the recordings live.
    #[serde(skip)]
    pub dir: PathBuf,
}

impl GoldenManifest {
    /// Reads the manifest at `path`.
    ///
    /// # Errors
    /// [`ReplayError::Manifest`] if it is unreadable, not valid, has a
    /// negative tolerance or two cases of one name.
    pub fn load(path: &Path) -> Result<Self, ReplayError> {
        let error = |reason: String| ReplayError::Manifest {
            path: path.to_path_buf(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| error(e.to_string()))?;
        let mut manifest: GoldenManifest =
            toml::from_str(&text).map_err(|e| error(e.to_string()))?;
        if !(manifest.rtol >= 0.0 && manifest.atol >= 0.0) {
            return Err(error("rtol and atol must be ≥ 0".to_owned()));
        }
        let mut names: Vec<&str> = manifest.cases.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(error(format!("two cases are named {:?}", w[0])));
        }
        manifest.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(manifest)
    }

    /// The golden recording of `case`.
    pub fn recording(&self, case: &GoldenCase) -> PathBuf {
        self.dir.join(format!("{}.mcap", case.name))
    }

    /// The tolerances a fresh run must meet.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances::uniform(Tolerance {
            rtol: self.rtol,
            atol: self.atol,
        })
    }
}
