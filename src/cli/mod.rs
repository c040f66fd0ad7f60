//! One module per subcommand of the `braver` binary.

pub mod airframe;
pub mod analyze;
pub mod common;
pub mod decode;
pub mod fly;
pub mod hil;
pub mod link;
pub mod live;
pub mod modes;
pub mod monte_carlo;
pub mod overrides;
pub mod replay;
pub mod runs_parquet;
pub mod scenarios;
pub mod sim;
pub mod trim;
