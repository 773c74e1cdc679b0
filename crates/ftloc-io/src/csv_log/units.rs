//! The units a wrench log may be written in (`--force-unit`, `--torque-unit`,
//! `--time-unit`, and for the IMU columns `--accel-unit`, `--gyro-unit`).

use std::fmt;
use std::str::FromStr;

/// The unit of the force columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForceUnit {
    /// Newtons (`N`), the default.
    #[default]
    Newton,
    /// Millinewtons (`mN`).
    Millinewton,
}

/// The unit of the torque columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TorqueUnit {
    /// Newton-metres (`Nm`), the default.
    #[default]
    NewtonMetre,
    /// Newton-millimetres (`Nmm`).
    NewtonMillimetre,
}

/// The unit of a time column named `t`, `time` or `timestamp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeUnit {
    /// Seconds (`s`), the default.
    #[default]
    Second,
    /// Milliseconds (`ms`).
    Millisecond,
    /// Microseconds (`us`).
    Microsecond,
    /// Nanoseconds (`ns`), read as integers (no rounding at epoch times).
    Nanosecond,
}

impl TimeUnit {
    /// Every unit, from the largest.
    pub const ALL: [TimeUnit; 4] = [Self::Second, Self::Millisecond, Self::Microsecond, Self::Nanosecond];

    /// Factor from this unit to seconds.
    pub const fn to_seconds(self) -> f64 {
        match self {
            Self::Second => 1.0,
            Self::Millisecond => 1e-3,
            Self::Microsecond => 1e-6,
            Self::Nanosecond => 1e-9,
        }
    }

    /// The flag value (`s`, `ms`, `us`, `ns`).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Second => "s",
            Self::Millisecond => "ms",
            Self::Microsecond => "us",
            Self::Nanosecond => "ns",
        }
    }

    /// The unit's name in words (`milliseconds`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Second => "seconds",
            Self::Millisecond => "milliseconds",
            Self::Microsecond => "microseconds",
            Self::Nanosecond => "nanoseconds",
        }
    }
}

impl FromStr for TimeUnit {
    type Err = UnknownUnit;

    /// `s`, `ms`, `us` (or `µs`) or `ns` (any case).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_lowercase().as_str() {
            "s" | "sec" | "secs" | "second" | "seconds" => Ok(Self::Second),
            "ms" | "millisecond" | "milliseconds" => Ok(Self::Millisecond),
            "us" | "µs" | "μs" | "microsecond" | "microseconds" => Ok(Self::Microsecond),
            "ns" | "nanosecond" | "nanoseconds" => Ok(Self::Nanosecond),
            _ => Err(UnknownUnit {
                quantity: "time",
                given: s.to_owned(),
                accepted: "s, ms, us, ns",
            }),
        }
    }
}

impl fmt::Display for TimeUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Standard gravity (m/s²), the value of one `g` for `--accel-unit g`.
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;

/// The unit of the accelerometer columns (`ax,ay,az`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AccelUnit {
    /// Metres per second squared (`m/s2`), the default (`sensor_msgs/Imu`'s unit).
    #[default]
    MetrePerSecondSquared,
    /// Multiples of standard gravity (`g`, 9.80665 m/s²), as many IMUs log.
    StandardGravity,
}

impl AccelUnit {
    /// Factor from this unit to m/s².
    pub const fn to_metre_per_second_squared(self) -> f64 {
        match self {
            Self::MetrePerSecondSquared => 1.0,
            Self::StandardGravity => STANDARD_GRAVITY_M_PER_S2,
        }
    }
}

impl FromStr for AccelUnit {
    type Err = UnknownUnit;

    /// `m/s2` (also `m/s^2`, `m/s²`, `mps2`) or `g` (any case).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_lowercase().as_str() {
            "m/s2" | "m/s^2" | "m/s²" | "m/s/s" | "mps2" | "m*s^-2" => Ok(Self::MetrePerSecondSquared),
            "g" | "g0" | "gee" => Ok(Self::StandardGravity),
            _ => Err(UnknownUnit {
                quantity: "acceleration",
                given: s.to_owned(),
                accepted: "m/s2, g",
            }),
        }
    }
}

impl fmt::Display for AccelUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::MetrePerSecondSquared => "m/s2",
            Self::StandardGravity => "g",
        })
    }
}

/// The unit of the gyro columns (`wx,wy,wz`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GyroUnit {
    /// Radians per second (`rad/s`), the default (`sensor_msgs/Imu`'s unit).
    #[default]
    RadianPerSecond,
    /// Degrees per second (`deg/s`), as many IMUs log.
    DegreePerSecond,
}

impl GyroUnit {
    /// Factor from this unit to rad/s.
    pub const fn to_radian_per_second(self) -> f64 {
        match self {
            Self::RadianPerSecond => 1.0,
            Self::DegreePerSecond => std::f64::consts::PI / 180.0,
        }
    }
}

impl FromStr for GyroUnit {
    type Err = UnknownUnit;

    /// `rad/s` (also `rads`, `rad_s`) or `deg/s` (also `dps`, `°/s`, `degs`; any case).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_lowercase().as_str() {
            "rad/s" | "rads" | "rad_s" | "rad*s^-1" | "radps" => Ok(Self::RadianPerSecond),
            "deg/s" | "degs" | "deg_s" | "dps" | "°/s" | "degps" => Ok(Self::DegreePerSecond),
            _ => Err(UnknownUnit {
                quantity: "angular velocity",
                given: s.to_owned(),
                accepted: "rad/s, deg/s",
            }),
        }
    }
}

impl fmt::Display for GyroUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::RadianPerSecond => "rad/s",
            Self::DegreePerSecond => "deg/s",
        })
    }
}

/// A unit name that is not one of the accepted ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {quantity} unit {given:?}; use one of {accepted}")]
pub struct UnknownUnit {
    /// `"force"`, `"torque"`, `"time"`, `"acceleration"` or `"angular velocity"`.
    pub quantity: &'static str,
    /// What was given.
    pub given: String,
    /// The accepted names.
    pub accepted: &'static str,
}

impl ForceUnit {
    /// Factor from this unit to newtons.
    pub const fn to_newton(self) -> f64 {
        match self {
            Self::Newton => 1.0,
            Self::Millinewton => 1e-3,
        }
    }
}

impl TorqueUnit {
    /// Factor from this unit to newton-metres.
    pub const fn to_newton_metre(self) -> f64 {
        match self {
            Self::NewtonMetre => 1.0,
            Self::NewtonMillimetre => 1e-3,
        }
    }
}

impl FromStr for ForceUnit {
    type Err = UnknownUnit;

    /// `N` or `mN` (also `newton`, `millinewton`; any case).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "n" | "newton" | "newtons" => Ok(Self::Newton),
            "mn" | "millinewton" | "millinewtons" => Ok(Self::Millinewton),
            _ => Err(UnknownUnit {
                quantity: "force",
                given: s.to_owned(),
                accepted: "N, mN",
            }),
        }
    }
}

impl FromStr for TorqueUnit {
    type Err = UnknownUnit;

    /// `Nm` or `Nmm` (also `N*m`, `N.m`, `N*mm`, `N.mm`; any case).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "nm" | "n*m" | "n.m" | "n·m" => Ok(Self::NewtonMetre),
            "nmm" | "n*mm" | "n.mm" | "n·mm" => Ok(Self::NewtonMillimetre),
            _ => Err(UnknownUnit {
                quantity: "torque",
                given: s.to_owned(),
                accepted: "Nm, Nmm",
            }),
        }
    }
}

impl fmt::Display for ForceUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Newton => "N",
            Self::Millinewton => "mN",
        })
    }
}

impl fmt::Display for TorqueUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NewtonMetre => "Nm",
            Self::NewtonMillimetre => "Nmm",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_case_insensitively() {
        assert_eq!("Nmm".parse::<TorqueUnit>(), Ok(TorqueUnit::NewtonMillimetre));
        assert_eq!("nm".parse::<TorqueUnit>(), Ok(TorqueUnit::NewtonMetre));
        assert_eq!("mN".parse::<ForceUnit>(), Ok(ForceUnit::Millinewton));
        assert_eq!("N".parse::<ForceUnit>(), Ok(ForceUnit::Newton));
        assert_eq!("kN".parse::<ForceUnit>().unwrap_err().quantity, "force");
        assert_eq!("lbf*in".parse::<TorqueUnit>().unwrap_err().quantity, "torque");
        assert_eq!("MS".parse::<TimeUnit>(), Ok(TimeUnit::Millisecond));
        assert_eq!("µs".parse::<TimeUnit>(), Ok(TimeUnit::Microsecond));
        assert_eq!("ns".parse::<TimeUnit>(), Ok(TimeUnit::Nanosecond));
        assert_eq!("min".parse::<TimeUnit>().unwrap_err().quantity, "time");
        assert_eq!("G".parse::<AccelUnit>(), Ok(AccelUnit::StandardGravity));
        assert_eq!("m/s^2".parse::<AccelUnit>(), Ok(AccelUnit::MetrePerSecondSquared));
        assert_eq!("ft/s2".parse::<AccelUnit>().unwrap_err().quantity, "acceleration");
        assert_eq!("DEG/S".parse::<GyroUnit>(), Ok(GyroUnit::DegreePerSecond));
        assert_eq!("rad/s".parse::<GyroUnit>(), Ok(GyroUnit::RadianPerSecond));
        assert_eq!("rpm".parse::<GyroUnit>().unwrap_err().quantity, "angular velocity");
        for u in [AccelUnit::MetrePerSecondSquared, AccelUnit::StandardGravity] {
            assert_eq!(u.to_string().parse::<AccelUnit>(), Ok(u));
        }
        for u in [GyroUnit::RadianPerSecond, GyroUnit::DegreePerSecond] {
            assert_eq!(u.to_string().parse::<GyroUnit>(), Ok(u));
        }
        assert_eq!(
            AccelUnit::StandardGravity.to_metre_per_second_squared(),
            STANDARD_GRAVITY_M_PER_S2
        );
        assert!((GyroUnit::DegreePerSecond.to_radian_per_second() * 180.0 - std::f64::consts::PI).abs() < 1e-15);
        for u in TimeUnit::ALL {
            assert_eq!(u.as_str().parse::<TimeUnit>(), Ok(u));
        }
    }
}
