//! tmp
pub mod params;
pub mod snapshot;
pub mod url;
