//! One module per subcommand; each has its clap `Args` and a `run`.

pub mod calibrate;
pub mod calibrate_motion;
pub mod convert;
pub mod demo;
pub mod experiment;
pub mod live;
pub mod locate;
pub mod ros2;
pub mod sidecar;
pub mod sim_sensor;
pub mod simulate;
pub mod start_time;
pub mod stream;
