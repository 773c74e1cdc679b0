//! One module per subcommand; each has its clap `Args` and a `run`. What
//! several commands share lives outside `cmd/` (`crate::input`,
//! `crate::output`, `crate::stream`, `crate::locate` (the work of `locate`,
//! which `demo` runs on its log too), ...): no command imports another.

pub mod calibrate;
pub mod convert;
pub mod demo;
pub mod experiment;
pub mod live;
pub mod locate;
pub mod ros2;
pub mod sim_sensor;
pub mod simulate;
