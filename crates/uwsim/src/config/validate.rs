//! Validation that reports every bad field at once: a [`Checker`] collects `field: reason`
//! issues (fields by their dotted path inside the table being checked) while every check runs.
//! The scenario and the learners' settings are both checked this way.

use crate::error::{FieldIssue, Result, UwsimError};

pub use crate::error::describe;

/// Collects `field: reason` issues during validation.
#[derive(Debug, Default)]
pub struct Checker {
    issues: Vec<FieldIssue>,
}

impl Checker {
    /// Records that `field` is wrong, and why.
    pub fn fail(&mut self, field: &str, reason: impl Into<String>) {
        self.issues.push(FieldIssue {
            field: field.to_string(),
            reason: reason.into(),
        });
    }

    /// Finite and strictly positive. Returns whether it passed.
    pub fn positive(&mut self, field: &str, value: f64) -> bool {
        if !self.finite(field, value) {
            return false;
        }
        if value <= 0.0 {
            self.fail(field, format!("must be > 0, got {value}"));
            return false;
        }
        true
    }

    /// Finite and ≥ 0.
    pub fn non_negative(&mut self, field: &str, value: f64) -> bool {
        if !self.finite(field, value) {
            return false;
        }
        if value < 0.0 {
            self.fail(field, format!("must be >= 0, got {value}"));
            return false;
        }
        true
    }

    /// Finite (not NaN, not infinite).
    pub fn finite(&mut self, field: &str, value: f64) -> bool {
        if !value.is_finite() {
            self.fail(field, format!("must be a finite number, got {value}"));
            return false;
        }
        true
    }

    /// Finite and inside the closed range `[lo, hi]`.
    pub fn within(&mut self, field: &str, value: f64, lo: f64, hi: f64) -> bool {
        if !self.finite(field, value) {
            return false;
        }
        if value < lo || value > hi {
            self.fail(field, format!("must be in [{lo}, {hi}], got {value}"));
            return false;
        }
        true
    }

    /// `lo_value < hi_value` (or `<=` when `allow_equal`), both assumed already checked finite.
    pub fn ordered(&mut self, lo: (&str, f64), hi: (&str, f64), allow_equal: bool) -> bool {
        let ok = if allow_equal {
            lo.1 <= hi.1
        } else {
            lo.1 < hi.1
        };
        if !ok {
            let rel = if allow_equal { "<=" } else { "<" };
            self.fail(
                lo.0,
                format!("must be {rel} {} ({}), got {}", hi.0, hi.1, lo.1),
            );
        }
        ok
    }

    /// A whole number at least `min`.
    pub fn count_at_least(&mut self, field: &str, value: usize, min: usize) -> bool {
        if value < min {
            self.fail(field, format!("must be >= {min}, got {value}"));
            return false;
        }
        true
    }

    /// Every component finite.
    pub fn finite_vec(&mut self, field: &str, v: [f64; 3]) -> bool {
        let mut ok = true;
        for (i, c) in v.iter().enumerate() {
            ok &= self.finite(&format!("{field}[{i}]"), *c);
        }
        ok
    }

    /// A whole number in `[lo, hi]`.
    pub fn count_within(&mut self, field: &str, value: usize, lo: usize, hi: usize) -> bool {
        if value < lo || value > hi {
            self.fail(field, format!("must be in [{lo}, {hi}], got {value}"));
            return false;
        }
        true
    }

    /// A non-empty list of whole numbers, each in `[lo, hi]` (the hidden widths of a network).
    pub fn counts_within(&mut self, field: &str, values: &[usize], lo: usize, hi: usize) -> bool {
        if values.is_empty() || values.iter().any(|&v| v < lo || v > hi) {
            self.fail(
                field,
                format!("must list 1 or more whole numbers in [{lo}, {hi}], got {values:?}"),
            );
            return false;
        }
        true
    }

    /// Every issue found, in the order found.
    pub fn into_issues(self) -> Vec<FieldIssue> {
        self.issues
    }

    /// `Ok` when nothing was found, else every issue as a scenario error.
    pub fn finish(self) -> Result<()> {
        if self.issues.is_empty() {
            Ok(())
        } else {
            Err(UwsimError::InvalidScenario(self.issues))
        }
    }
}
