//! Tolerances: when two fields count as equal, globally or per topic/field
//! from a TOML file, and the [`Glob`] patterns that select topics and fields.
//!
//! A field is within tolerance when
//!
//! ```text
//! max_k |a_k − b_k|  ≤  atol + rtol · max_k max(|a_k|, |b_k|)
//! ```
//!
//! over its aligned samples k: `rtol` is relative to the field's largest
//! magnitude in either run, not to each sample, so a signal's zero crossings
//! do not fail a relative tolerance; the test is symmetric in a and b.
//! `rtol = atol = 0` (the default) asks for identical values, like diff(1).
//!
//! The TOML file:
//!
//! ```toml
//! rtol = 1e-9              # defaults for every field (the CLI's --rtol/--atol override them)
//! atol = 0.0
//!
//! [[rule]]                 # later rules win over earlier ones
//! topic = "/bridge/*"      # glob on the topic (omitted: every topic)
//! field = "acceleration"   # glob on the field path (omitted: every field)
//! atol = 1e-6              # rtol and/or atol; the other keeps its value
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::ReplayError;

/// A shell-like pattern: `*` matches any run of characters (`/`, `.` and
/// brackets included), `?` any one character; everything else, `[` and `]`
/// too, is literal, so `wheels[*].force` and `q[3]` mean what they say.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(transparent)]
pub struct Glob(String);

impl Glob {
    /// The pattern `pattern`.
    pub fn new(pattern: &str) -> Self {
        Glob(pattern.to_owned())
    }

    /// The pattern text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// Whether `text` matches the whole pattern.
    pub fn matches(&self, text: &str) -> bool {
        let p: Vec<char> = self.0.chars().collect();
        let t: Vec<char> = text.chars().collect();
        // Greedy with one backtrack point (the last `*`): linear for most patterns.
        let (mut i, mut j) = (0usize, 0usize);
        let mut star: Option<(usize, usize)> = None;
        while j < t.len() {
            match p.get(i) {
                Some('*') => {
                    star = Some((i, j));
                    i += 1;
                }
                Some(&c) if c == '?' || c == t[j] => {
                    i += 1;
                    j += 1;
                }
                _ => match star {
                    Some((si, sj)) => {
                        i = si + 1;
                        j = sj + 1;
                        star = Some((si, sj + 1));
                    }
                    None => return false,
                },
            }
        }
        p[i..].iter().all(|&c| c == '*')
    }
}

/// Relative and absolute tolerance of one field (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerance {
    /// Relative tolerance, a fraction of the field's largest magnitude \[1\].
    pub rtol: f64,
    /// Absolute tolerance, in the field's unit.
    pub atol: f64,
}

impl Tolerance {
    /// Identical values only.
    pub const EXACT: Tolerance = Tolerance {
        rtol: 0.0,
        atol: 0.0,
    };

    /// The allowed |a − b| for a field whose largest magnitude is `scale`.
    pub fn bound(&self, scale: f64) -> f64 {
        self.atol + self.rtol * scale
    }

    /// `max_abs / bound(scale)`: ≤ 1 within tolerance; 0 for identical
    /// values; infinite for any difference under a zero bound. Orders fields
    /// worst first.
    pub fn ratio(&self, max_abs: f64, scale: f64) -> f64 {
        let bound = self.bound(scale);
        if max_abs == 0.0 {
            0.0
        } else if bound > 0.0 {
            max_abs / bound
        } else {
            f64::INFINITY
        }
    }
}

/// One rule of a tolerance file.
#[derive(Debug, Clone, PartialEq)]
struct Rule {
    topic: Option<Glob>,
    field: Option<Glob>,
    rtol: Option<f64>,
    atol: Option<f64>,
}

/// Tolerances for every field: a default and rules by topic/field glob.
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    default: Tolerance,
    rules: Vec<Rule>,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self::uniform(Tolerance::EXACT)
    }
}

/// The TOML file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    rtol: Option<f64>,
    atol: Option<f64>,
    #[serde(default)]
    rule: Vec<RuleSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RuleSpec {
    topic: Option<String>,
    field: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
}

impl Tolerances {
    /// `tolerance` for every field.
    pub fn uniform(tolerance: Tolerance) -> Self {
        Self {
            default: tolerance,
            rules: Vec::new(),
        }
    }

    /// Reads a tolerance file (format in the module docs).
    ///
    /// # Errors
    /// [`ReplayError::Tolerances`]: unreadable, not TOML, unknown key,
    /// negative or non-finite tolerance, a rule without a glob or a value.
    pub fn from_file(path: &Path) -> Result<Self, ReplayError> {
        let text = std::fs::read_to_string(path).map_err(|e| ReplayError::Tolerances {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        Self::from_toml(&text).map_err(|reason| ReplayError::Tolerances {
            path: path.to_path_buf(),
            reason,
        })
    }

    /// Parses the text of a tolerance file.
    ///
    /// # Errors
    /// The reason, as for [`from_file`](Self::from_file).
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let spec: FileSpec = toml::from_str(text).map_err(|e| e.to_string())?;
        let check = |key: &str, v: Option<f64>| match v {
            Some(x) if !(x.is_finite() && x >= 0.0) => {
                Err(format!("{key} = {x}: a tolerance must be finite and ≥ 0"))
            }
            _ => Ok(v),
        };
        let default = Tolerance {
            rtol: check("rtol", spec.rtol)?.unwrap_or(0.0),
            atol: check("atol", spec.atol)?.unwrap_or(0.0),
        };
        let mut rules = Vec::with_capacity(spec.rule.len());
        for (i, r) in spec.rule.into_iter().enumerate() {
            if r.topic.is_none() && r.field.is_none() {
                return Err(format!(
                    "rule {}: give `topic` and/or `field` (set the top-level rtol/atol for every field)",
                    i + 1
                ));
            }
            if r.rtol.is_none() && r.atol.is_none() {
                return Err(format!("rule {}: give `rtol` and/or `atol`", i + 1));
            }
            rules.push(Rule {
                topic: r.topic.as_deref().map(Glob::new),
                field: r.field.as_deref().map(Glob::new),
                rtol: check(&format!("rule {} rtol", i + 1), r.rtol)?,
                atol: check(&format!("rule {} atol", i + 1), r.atol)?,
            });
        }
        Ok(Self { default, rules })
    }

    /// The same rules with the default's `rtol` and/or `atol` replaced (the
    /// command line's `--rtol`/`--atol`).
    pub fn with_default(mut self, rtol: Option<f64>, atol: Option<f64>) -> Self {
        if let Some(r) = rtol {
            self.default.rtol = r;
        }
        if let Some(a) = atol {
            self.default.atol = a;
        }
        self
    }

    /// The default tolerance.
    pub fn default_tolerance(&self) -> Tolerance {
        self.default
    }

    /// The tolerance of `field` on `topic`: the default, then every matching
    /// rule in order.
    pub fn for_field(&self, topic: &str, field: &str) -> Tolerance {
        let mut t = self.default;
        for rule in &self.rules {
            let topic_ok = rule.topic.as_ref().is_none_or(|g| g.matches(topic));
            let field_ok = rule.field.as_ref().is_none_or(|g| g.matches(field));
            if topic_ok && field_ok {
                t.rtol = rule.rtol.unwrap_or(t.rtol);
                t.atol = rule.atol.unwrap_or(t.atol);
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs_treat_brackets_literally() {
        let g = Glob::new("wheels[*].force");
        assert!(g.matches("wheels[0].force"));
        assert!(g.matches("wheels[12].force"));
        assert!(!g.matches("wheels[0].static_force"));
        assert!(Glob::new("q[3]").matches("q[3]"));
        assert!(!Glob::new("q[3]").matches("q3"));
        assert!(Glob::new("/vehicles/*/state").matches("/vehicles/10/state"));
        assert!(Glob::new("*").matches(""));
        assert!(Glob::new("q?dot[?]").matches("q_dot[1]"));
        assert!(!Glob::new("q").matches("q_dot"));
        assert!(Glob::new("*a*b*").matches("xxaxxbxx"));
        assert!(!Glob::new("*a*b").matches("xxaxxbxx"));
    }

    #[test]
    fn rules_apply_in_order_over_the_default() {
        let t = Tolerances::from_toml(
            r#"
            rtol = 1e-9
            [[rule]]
            topic = "/bridge/*"
            atol = 1e-6
            [[rule]]
            topic = "/bridge/midspan"
            field = "acceleration"
            rtol = 1e-3
            "#,
        )
        .unwrap();
        assert_eq!(
            t.for_field("/bridge/midspan", "acceleration"),
            Tolerance {
                rtol: 1e-3,
                atol: 1e-6
            }
        );
        assert_eq!(
            t.for_field("/bridge/modal", "q[0]"),
            Tolerance {
                rtol: 1e-9,
                atol: 1e-6
            }
        );
        assert_eq!(
            t.for_field("/run/summary", "dt"),
            Tolerance {
                rtol: 1e-9,
                atol: 0.0
            }
        );
        let cli = t.with_default(Some(0.5), None);
        assert_eq!(cli.for_field("/run/summary", "dt").rtol, 0.5);
    }

    #[test]
    fn bad_files_are_refused_with_the_reason() {
        for (text, needle) in [
            ("rtol = -1.0", "finite and ≥ 0"),
            ("rtoll = 1.0", "unknown field"),
            ("[[rule]]\natol = 1.0", "topic"),
            ("[[rule]]\ntopic = \"/a\"", "rtol"),
        ] {
            let e = Tolerances::from_toml(text).unwrap_err();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }

    #[test]
    fn ratio_orders_differences() {
        let t = Tolerance {
            rtol: 1e-3,
            atol: 0.0,
        };
        assert_eq!(t.ratio(0.0, 1.0), 0.0);
        assert!((t.ratio(2e-3, 1.0) - 2.0).abs() < 1e-12);
        assert_eq!(Tolerance::EXACT.ratio(1e-300, 1.0), f64::INFINITY);
    }
}
