//! 6-DOF flight dynamics of the Braver mini airplane (Guerrero, Martinez, Garcia and Martinez,
//! "Mini Airplane: Design, Aerodynamic Modeling and Stability", CCE 2014).
//!
//! - [`frames`]: R(η), B(α, β), X(η), M(η), C(η, η̇) — eqs. (2)–(8);
//! - [`airframe`]: the airframe file, the Braver embedded as [`Airframe::default`];
//! - [`aero`]: coefficients derived from the geometry; [`propulsion`]: motor and propeller;
//! - [`model`]: forces, moments and both forms of the equations of motion — eqs. (4), (9);
//! - [`rk4`]: the integrator; [`multistep`]: the choice of it, and Adams–Bashforth;
//! - [`trim`]: steady flight; [`modes`]: linearisation and modes;
//! - [`handling`]: the modes against MIL-F-8785C; [`dispersion`]: a world unlike its model;
//! - [`atmosphere`]: air density; [`wind`]: mean wind and Dryden turbulence;
//! - [`seeded`]: the simulator's one random generator, the same stream on every target.
//!
//! ```
//! use braver_dynamics::{Aircraft, trim::{trim, TrimRequest}};
//! let aircraft = Aircraft::default();
//! let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
//! assert!(t.alpha_rad.to_degrees() > 1.0 && t.alpha_rad.to_degrees() < 8.0);
//! ```

pub mod aero;
pub mod airframe;
mod airframe_file;
mod airframe_limits;
pub mod atmosphere;
pub mod dispersion;
pub mod error;
pub mod frames;
pub mod handling;
pub mod model;
pub mod modes;
pub mod multistep;
pub mod propulsion;
pub mod rk4;
pub mod seeded;
pub mod state;
pub mod sweep;
pub mod toml_location;
pub mod trim;
pub mod turn;
pub mod wind;

pub use airframe::Airframe;
pub use error::{AirframeError, DynamicsError, TrimError};
pub use model::{Aircraft, DerivativesAt, Environment, Loads};
pub use state::{Controls, State};
