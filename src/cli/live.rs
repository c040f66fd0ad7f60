//! `braver sim --foxglove [ADDR]` and the fly configuration's `[foxglove]` table: the live view,
//! the flight log's channels served to Foxglove over WebSocket as the flight happens, from the
//! log's writer thread (never the control loop's).

use anyhow::Context;
use braver_flight::host::link_config::{DEFAULT_FOXGLOVE_ADDRESS, FoxgloveConfig};
use braver_io::live::LiveServer;
use braver_io::mcap_log::Publish;

/// The live view's flag.
#[derive(clap::Args, Debug, Clone)]
pub struct LiveArgs {
    /// Serve the flight live to Foxglove (its WebSocket protocol) on HOST:PORT, or PORT on
    /// 127.0.0.1 (0: any free port; the address is printed). The channels are the flight
    /// log's, with `/tf` placing the airplane in the 3D panel; add --realtime to watch.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = DEFAULT_FOXGLOVE_ADDRESS)]
    pub foxglove: Option<String>,
}

impl LiveArgs {
    /// The `[foxglove]` table these flags make, if any.
    pub fn config(&self) -> Option<FoxgloveConfig> {
        self.foxglove
            .as_ref()
            .map(|a| FoxgloveConfig { address: a.clone() })
    }
}

/// Starts the server of `config` (`what` names the option in errors) and says where it is.
pub fn start(config: Option<&FoxgloveConfig>, what: &str) -> anyhow::Result<Option<LiveServer>> {
    let Some(c) = config else {
        return Ok(None);
    };
    let (host, port) = c.host_port().map_err(|m| anyhow::anyhow!("{what}: {m}"))?;
    let server = LiveServer::start(&host, port).with_context(|| what.to_string())?;
    eprintln!(
        "foxglove: serving the flight on ws://{host}:{}",
        server.port()
    );
    Ok(Some(server))
}

/// The log writer's hook of `server`.
pub fn publisher(server: Option<&LiveServer>) -> Option<Box<dyn Publish>> {
    server.map(|s| Box::new(s.publisher()) as Box<dyn Publish>)
}
