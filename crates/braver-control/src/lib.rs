//! Linear analysis, discretisation, runtime compensators and the paper's control laws for the
//! Braver mini airplane (Guerrero et al., CCE 2014, Section IV).
//!
//! - [`tf`], [`mod@margins`], [`timeresp`]: continuous transfer functions, every gain/phase margin
//!   of a conditionally stable loop, exact step and impulse responses.
//! - [`discretize`]: Tustin (optionally pre-warped), zero-order hold and matched pole-zero,
//!   output as second-order sections in f64 with a pole at z = 1 in its own section.
//! - [`sos`], [`butterworth`]: the allocation-free runtime filter with saturation and
//!   anti-windup, and Butterworth pre-filters.
//! - [`attitude`], [`range`], [`outer`]: the saturated attitude law (eqs. (10)–(16)) with
//!   allocation to the surfaces, the range (thrust) compensator (eqs. (17)–(18)), and the
//!   outer loops (altitude, heading, airspeed).
//!
//! ```
//! use braver_control::{margins, range::paper_loop};
//! // The paper's range loop at the airframe's 0.7 kg: one gain crossover, two phase
//! // crossovers (conditionally stable), closed loop stable.
//! let m = margins(&paper_loop(0.7).unwrap()).unwrap();
//! assert_eq!((m.gain_crossovers.len(), m.phase_crossovers.len()), (1, 2));
//! assert!((m.gain_crossovers[0].omega_radps - 3.131).abs() < 1e-3);
//! assert!(m.closed_loop_stable);
//! ```

pub mod attitude;
pub mod butterworth;
pub mod discretize;
pub mod error;
pub mod margins;
pub mod outer;
pub mod poly;
pub mod range;
pub mod sos;
pub mod tf;
pub mod timeresp;

pub use error::{ControlError, Result};
pub use margins::{GainCrossover, Margins, PhaseCrossover, margins};
pub use tf::{BodePoint, TransferFunction, Zpk};
