//! One module per subcommand of the `braver` binary.

pub mod airframe;
pub mod analyze;
pub mod common;
pub mod modes;
pub mod trim;
