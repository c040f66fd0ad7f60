//! Errors of the analysis and design functions (the runtime filters never fail).

use thiserror::Error;

/// Everything that can go wrong when building or analysing a linear system.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A polynomial was given with no coefficients at all.
    #[error("the {which} polynomial has no coefficients")]
    EmptyPolynomial {
        /// `"numerator"` or `"denominator"`.
        which: &'static str,
    },
    /// The denominator's leading (highest-power) coefficient is zero.
    #[error(
        "the denominator's leading coefficient is zero (coefficients are highest power first; drop the leading zeros)"
    )]
    ZeroLeadingDenominator,
    /// The denominator is identically zero.
    #[error("the denominator is identically zero")]
    ZeroDenominator,
    /// A coefficient, gain, root or parameter is NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// What held the non-finite value.
        what: &'static str,
    },
    /// The numerator's degree exceeds the denominator's.
    #[error("improper transfer function: numerator degree {num} > denominator degree {den}")]
    Improper {
        /// Numerator degree.
        num: usize,
        /// Denominator degree.
        den: usize,
    },
    /// A sample rate, sample time or cut-off that must be positive is not.
    #[error("{what} must be positive and finite, got {value}")]
    NonPositive {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter is outside its admissible range.
    #[error("{what}: {why}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// Why it is rejected.
        why: String,
    },
    /// The eigenvalue (Schur) iteration did not converge.
    #[error("eigenvalue computation did not converge")]
    NoConvergence,
    /// A quantity is undefined for this system (e.g. the steady state of an unstable response).
    #[error("{0}")]
    Undefined(String),
    /// The runtime filter's section count does not match the design's.
    #[error("the filter holds {expected} sections but the design has {got}")]
    SectionCount {
        /// Sections of the runtime filter type.
        expected: usize,
        /// Sections of the design.
        got: usize,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, ControlError>;
