//! One module per subcommand; each has its clap `Args` and a `run`. What
//! several commands share lives outside `cmd/` (`crate::input`,
//! `crate::output`, `crate::stream`, ...): no command imports another
//! (but `demo`, which runs `locate`'s library function on its log).

pub mod calibrate;
pub mod convert;
pub mod demo;
pub mod experiment;
pub mod live;
pub mod locate;
pub mod ros2;
pub mod sim_sensor;
pub mod simulate;
