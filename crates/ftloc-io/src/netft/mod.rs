//! The ATI Net F/T driver: the RDT protocol over UDP, the device's
//! configuration over HTTP, and a loopback emulator.
//!
//! * [`protocol`]: requests, records and datagrams on the wire.
//! * [`calibration`]: counts to SI, units, `netftapi2.xml`.
//! * [`http`]: the HTTP GET (ureq) that reads `netftapi2.xml`.
//! * [`sequence`]: loss, reordering and duplicates from `rdt_sequence`.
//! * [`client`]: [`NetFtClient`], start/stop/bias and the receive loop.
//! * [`emulator`]: [`Emulator`], a Net F/T on 127.0.0.1 with injectable faults.
//!
//! ```no_run
//! use std::time::Duration;
//! use ftloc_io::netft::{self, Calibration, ClientOptions, NetFtClient, StreamMode};
//!
//! let device = "127.0.0.1:49152".parse().unwrap();
//! let xml = netft::http::get("127.0.0.1", 80, "/netftapi2.xml", Duration::from_secs(2))?;
//! let calibration = netft::DeviceConfig::parse_xml(&xml)?.calibration;
//! let mut client = NetFtClient::connect(device, calibration, ClientOptions::default())?;
//! client.start(StreamMode::RealTime, 0)?;
//! loop {
//!     client.poll(|reading| println!("{:?}", reading.wrench.force))?;
//! }
//! # Ok::<(), netft::NetFtError>(())
//! ```
//!
//! Reference: ATI Industrial Automation, "Net F/T Installation and Operation
//! Manual", document 9620-05-NET FT (RDT interface, netftapi2.xml).

pub mod calibration;
pub mod client;
pub mod emulator;
pub mod error;
pub mod http;
pub mod protocol;
pub mod sequence;

pub use calibration::{Calibration, DeviceConfig};
pub use client::{ClientOptions, NetFtClient, Reading, StreamMode, StreamStats};
pub use emulator::{AfterEnd, Emulator, EmulatorConfig, EmulatorStats, Faults};
pub use error::NetFtError;
pub use protocol::{Command, RDT_PORT, Record, Request};
pub use sequence::{SequenceStats, SequenceTracker, Verdict};

/// The path of the configuration document on the device's web server.
pub const CONFIG_PATH: &str = "/netftapi2.xml";
