//! Which DDS domain and network `ftloc ros2` joins, from the ROS 2
//! environment variables and `--localhost-only`, and the checks of the
//! names it is given.
//!
//! * `ROS_DOMAIN_ID`: the domain (0 when unset or empty; 0..=232, the
//!   range whose RTPS ports fit on Linux).
//! * `ROS_AUTOMATIC_DISCOVERY_RANGE` (Iron and later): `LOCALHOST` keeps
//!   the participant on 127.0.0.1 like `--localhost-only`; `SUBNET` and
//!   `SYSTEM_DEFAULT` (or unset) use every interface; `OFF` (no discovery
//!   at all) is refused, since the node would hear nothing.
//! * `ROS_LOCALHOST_ONLY=1` (Humble's variable) counts as `LOCALHOST` when
//!   `ROS_AUTOMATIC_DISCOVERY_RANGE` is unset.
//! * `ROS_STATIC_PEERS`: rustdds has no list of unicast peers; it always
//!   announces itself to the participants on 127.0.0.1, so `localhost` and
//!   `127.0.0.1` entries are served, others are ignored with a warning.

use anyhow::bail;

/// Highest domain id whose RTPS port numbers fit (7400 + 250·id + offsets < 65536).
pub const MAX_DOMAIN_ID: u16 = 232;

/// The participant's domain and network, as resolved from the environment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Settings {
    /// The DDS domain (`ROS_DOMAIN_ID`).
    pub domain_id: u16,
    /// Only 127.0.0.1 (`--localhost-only` or a localhost discovery range).
    pub localhost_only: bool,
    /// Why `localhost_only` is what it is, for the summary.
    pub range: &'static str,
    /// Warnings to print once (settings the DDS stack cannot honour).
    pub warnings: Vec<String>,
}

impl Settings {
    /// Reads the variables through `var` (the process environment in the
    /// binary, a map in tests).
    pub fn from_env(localhost_flag: bool, var: impl Fn(&str) -> Option<String>) -> anyhow::Result<Self> {
        let domain_id = match var("ROS_DOMAIN_ID").map(|v| v.trim().to_owned()) {
            None => 0,
            Some(v) if v.is_empty() => 0,
            Some(v) => match v.parse::<u16>() {
                Ok(id) if id <= MAX_DOMAIN_ID => id,
                _ => bail!(
                    "ROS_DOMAIN_ID={v}: not a domain id; give an integer from 0 to {MAX_DOMAIN_ID} \
                     (or unset it for domain 0)"
                ),
            },
        };
        let range_var = var("ROS_AUTOMATIC_DISCOVERY_RANGE").map(|v| v.trim().to_ascii_uppercase());
        let env_range = match range_var.as_deref() {
            None | Some("") => {
                if var("ROS_LOCALHOST_ONLY").is_some_and(|v| v.trim() == "1") {
                    Some("ROS_LOCALHOST_ONLY=1")
                } else {
                    None
                }
            }
            Some("LOCALHOST") => Some("ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST"),
            Some("SUBNET") | Some("SYSTEM_DEFAULT") => None,
            Some("OFF") => bail!(
                "ROS_AUTOMATIC_DISCOVERY_RANGE=OFF turns discovery off, so ftloc ros2 would hear no publisher; \
                 unset it, or set it to LOCALHOST or SUBNET"
            ),
            Some(other) => bail!(
                "ROS_AUTOMATIC_DISCOVERY_RANGE={other}: not a discovery range; give SUBNET, LOCALHOST, \
                 SYSTEM_DEFAULT or OFF (or unset it)"
            ),
        };
        let (localhost_only, range) = match (localhost_flag, env_range) {
            (true, _) => (true, "--localhost-only"),
            (false, Some(why)) => (true, why),
            (false, None) => (false, "all interfaces"),
        };
        let mut warnings = Vec::new();
        if let Some(peers) = var("ROS_STATIC_PEERS") {
            let ignored: Vec<&str> = peers
                .split(';')
                .map(str::trim)
                .filter(|p| !p.is_empty() && !matches!(*p, "localhost" | "127.0.0.1" | "::1"))
                .collect();
            if !ignored.is_empty() {
                warnings.push(format!(
                    "ROS_STATIC_PEERS: the DDS stack (rustdds) has no unicast peer list; {} ignored \
                     (participants on this machine are still found)",
                    ignored.join(", ")
                ));
            }
        }
        Ok(Self {
            domain_id,
            localhost_only,
            range,
            warnings,
        })
    }
}

/// Checks a ROS 2 topic name (absolute `/a/b` or relative `a/b`; the
/// tokens are letters, digits and `_`, not starting with a digit).
pub fn check_topic_name(topic: &str) -> anyhow::Result<()> {
    let body = topic.strip_prefix('/').unwrap_or(topic);
    let ok = !body.is_empty()
        && body.split('/').all(|token| {
            !token.is_empty()
                && !token.starts_with(|c: char| c.is_ascii_digit())
                && token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !token.contains("__")
        });
    if !ok {
        bail!(
            "--topic {topic:?}: not a ROS 2 topic name; give tokens of letters, digits and `_` \
             separated by `/`, not starting with a digit (e.g. /ft_sensor/wrench)"
        );
    }
    Ok(())
}

/// Checks a node name (letters, digits and `_`, not starting with a digit).
pub fn check_node_name(name: &str) -> anyhow::Result<()> {
    let ok = !name.is_empty()
        && !name.starts_with(|c: char| c.is_ascii_digit())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ok {
        bail!("--node-name {name:?}: not a ROS 2 node name; give letters, digits and `_`, not starting with a digit");
    }
    Ok(())
}

/// The ROS 2 topic of a DDS topic name (`rt/a/b` → `/a/b`), or `None` for
/// a DDS topic that is no ROS 2 topic (services, DDS built-ins).
#[cfg_attr(not(feature = "ros2-live"), allow(dead_code))]
pub fn ros_topic_of_dds(dds_name: &str) -> Option<String> {
    dds_name.strip_prefix("rt/").map(|rest| format!("/{rest}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn settings(flag: bool, vars: &[(&str, &str)]) -> anyhow::Result<Settings> {
        let map: HashMap<String, String> = vars.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        Settings::from_env(flag, |k| map.get(k).cloned())
    }

    #[test]
    fn domain_id_defaults_to_zero_and_is_range_checked() {
        assert_eq!(settings(false, &[]).unwrap().domain_id, 0);
        assert_eq!(settings(false, &[("ROS_DOMAIN_ID", "")]).unwrap().domain_id, 0);
        assert_eq!(settings(false, &[("ROS_DOMAIN_ID", " 42 ")]).unwrap().domain_id, 42);
        assert_eq!(settings(false, &[("ROS_DOMAIN_ID", "232")]).unwrap().domain_id, 232);
        for bad in ["233", "-1", "abc", "1.5"] {
            let e = settings(false, &[("ROS_DOMAIN_ID", bad)]).unwrap_err().to_string();
            assert!(e.contains("ROS_DOMAIN_ID") && e.contains("0 to 232"), "{e}");
        }
    }

    #[test]
    fn discovery_range_picks_localhost() {
        assert!(!settings(false, &[]).unwrap().localhost_only);
        assert!(settings(true, &[]).unwrap().localhost_only);
        let s = settings(false, &[("ROS_AUTOMATIC_DISCOVERY_RANGE", "localhost")]).unwrap();
        assert!(s.localhost_only);
        assert!(s.range.contains("LOCALHOST"));
        assert!(
            !settings(false, &[("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")])
                .unwrap()
                .localhost_only
        );
        assert!(settings(false, &[("ROS_LOCALHOST_ONLY", "1")]).unwrap().localhost_only);
        // The newer variable wins over the older one.
        let s = settings(
            false,
            &[("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET"), ("ROS_LOCALHOST_ONLY", "1")],
        )
        .unwrap();
        assert!(!s.localhost_only);
        assert!(settings(false, &[("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")]).is_err());
        assert!(settings(false, &[("ROS_AUTOMATIC_DISCOVERY_RANGE", "NEARBY")]).is_err());
    }

    #[test]
    fn static_peers_other_than_localhost_warn() {
        let s = settings(false, &[("ROS_STATIC_PEERS", "localhost;127.0.0.1")]).unwrap();
        assert!(s.warnings.is_empty());
        let s = settings(false, &[("ROS_STATIC_PEERS", "127.0.0.1; robot.local")]).unwrap();
        assert_eq!(s.warnings.len(), 1);
        assert!(s.warnings[0].contains("robot.local") && !s.warnings[0].contains("127.0.0.1,"));
    }

    #[test]
    fn topic_and_node_names() {
        for good in ["/force_torque_sensor_broadcaster/wrench", "wrench", "/a/b_c/d2"] {
            check_topic_name(good).unwrap();
        }
        for bad in ["", "/", "//a", "/a/", "/a b", "/1a", "/a/__b", "/a-b"] {
            assert!(check_topic_name(bad).is_err(), "{bad:?}");
        }
        check_node_name("ftloc_1").unwrap();
        assert!(check_node_name("1ftloc").is_err());
        assert!(check_node_name("ft/loc").is_err());
        assert_eq!(ros_topic_of_dds("rt/a/b").as_deref(), Some("/a/b"));
        assert_eq!(ros_topic_of_dds("DCPSParticipant"), None);
    }
}
