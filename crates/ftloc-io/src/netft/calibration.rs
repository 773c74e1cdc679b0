//! From counts to SI: counts per force and torque, the device's units, and
//! the device configuration read from `netftapi2.xml`.
//!
//! A record carries `Fx..Tz` in counts. The active configuration of the
//! Net F/T states how many counts make one unit (`<cfgcpf>` counts per
//! force unit, `<cfgcpt>` counts per torque unit) and which units those are
//! (`<scfgfu>`: lbf, N, klbf, kN, kgf, gf; `<scfgtu>`: lbf-in, lbf-ft, N-m,
//! N-mm, kN-m, kgf-cm, ...). So
//! `force_n = counts / cpf · (N per force unit)` and
//! `torque_nm = counts / cpt · (N·m per torque unit)`.

use ftloc_core::Wrench;
use nalgebra::Vector3;

use super::error::NetFtError;

/// Standard gravity (m/s²), for kilogram- and gram-force units.
const G0: f64 = 9.80665;
/// Newtons per pound-force (exact by definition).
const N_PER_LBF: f64 = 4.448_221_615_260_5;
/// Metres per inch (exact).
const M_PER_IN: f64 = 0.0254;
/// Metres per foot (exact).
const M_PER_FT: f64 = 0.3048;

/// Newtons per one unit of a force unit name (case-insensitive), `None` if
/// unknown. Accepts `N`, `kN`, `mN`, `lbf`/`lb`, `klbf`, `kgf`/`kg`, `gf`/`g`, `ozf`/`oz`.
pub fn newtons_per_force_unit(unit: &str) -> Option<f64> {
    Some(match normalise(unit).as_str() {
        "n" => 1.0,
        "kn" => 1e3,
        "mn" => 1e-3,
        "lbf" | "lb" => N_PER_LBF,
        "klbf" | "klb" => 1e3 * N_PER_LBF,
        "kgf" | "kg" => G0,
        "gf" | "g" => 1e-3 * G0,
        "ozf" | "oz" => N_PER_LBF / 16.0,
        _ => return None,
    })
}

/// Newton-metres per one unit of a torque unit name (case-insensitive,
/// separators `-`, `*`, `·`, ` ` optional), `None` if unknown. Accepts
/// `N-m`, `N-mm`, `N-cm`, `kN-m`, `lbf-in`, `lbf-ft`, `kgf-cm`, `kgf-m`, `gf-cm`, `ozf-in`.
pub fn newton_metres_per_torque_unit(unit: &str) -> Option<f64> {
    Some(match normalise(unit).as_str() {
        "nm" => 1.0,
        "nmm" => 1e-3,
        "ncm" => 1e-2,
        "knm" => 1e3,
        "lbfin" | "lbin" | "inlb" | "inlbf" => N_PER_LBF * M_PER_IN,
        "lbfft" | "lbft" | "ftlb" | "ftlbf" => N_PER_LBF * M_PER_FT,
        "kgfcm" | "kgcm" => G0 * 1e-2,
        "kgfm" | "kgm" => G0,
        "gfcm" | "gcm" => G0 * 1e-5,
        "ozfin" | "ozin" => N_PER_LBF / 16.0 * M_PER_IN,
        _ => return None,
    })
}

fn normalise(unit: &str) -> String {
    unit.chars()
        .filter(|c| !matches!(c, '-' | '*' | '·' | ' ' | '.' | '_'))
        .flat_map(char::to_lowercase)
        .collect()
}

/// How to turn a record's counts into a wrench in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Counts per force unit (`<cfgcpf>`).
    pub counts_per_force: f64,
    /// Counts per torque unit (`<cfgcpt>`).
    pub counts_per_torque: f64,
    /// Newtons per force unit (1 when the counts are per newton).
    pub newtons_per_force_unit: f64,
    /// Newton-metres per torque unit (1 when the counts are per N·m).
    pub newton_metres_per_torque_unit: f64,
}

impl Calibration {
    /// Counts per newton and per newton-metre (units already SI).
    ///
    /// # Errors
    /// [`NetFtError::InvalidCalibration`] unless both are finite and > 0.
    pub fn si(counts_per_force: f64, counts_per_torque: f64) -> Result<Self, NetFtError> {
        Self::with_units(counts_per_force, counts_per_torque, 1.0, 1.0)
    }

    /// Counts per device unit, with the size of those units in SI.
    ///
    /// # Errors
    /// [`NetFtError::InvalidCalibration`] unless all four are finite and > 0.
    pub fn with_units(
        counts_per_force: f64,
        counts_per_torque: f64,
        newtons_per_force_unit: f64,
        newton_metres_per_torque_unit: f64,
    ) -> Result<Self, NetFtError> {
        for (name, v) in [
            ("counts per force", counts_per_force),
            ("counts per torque", counts_per_torque),
            ("newtons per force unit", newtons_per_force_unit),
            ("newton-metres per torque unit", newton_metres_per_torque_unit),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(NetFtError::InvalidCalibration { what: name, value: v });
            }
        }
        Ok(Self {
            counts_per_force,
            counts_per_torque,
            newtons_per_force_unit,
            newton_metres_per_torque_unit,
        })
    }

    /// Counts per newton.
    pub fn counts_per_newton(&self) -> f64 {
        self.counts_per_force / self.newtons_per_force_unit
    }

    /// Counts per newton-metre.
    pub fn counts_per_newton_metre(&self) -> f64 {
        self.counts_per_torque / self.newton_metres_per_torque_unit
    }

    /// The wrench (N, N·m) of `Fx..Tz` counts.
    pub fn to_wrench(&self, counts: &[i32; 6]) -> Wrench {
        let f = self.newtons_per_force_unit / self.counts_per_force;
        let t = self.newton_metres_per_torque_unit / self.counts_per_torque;
        Wrench::new(
            Vector3::new(counts[0] as f64, counts[1] as f64, counts[2] as f64) * f,
            Vector3::new(counts[3] as f64, counts[4] as f64, counts[5] as f64) * t,
        )
    }

    /// The counts of a wrench (rounded, saturated at the i32 range); the
    /// inverse of [`Calibration::to_wrench`] up to quantisation.
    pub fn to_counts(&self, wrench: &Wrench) -> [i32; 6] {
        let v = wrench.to_vector();
        let mut out = [0i32; 6];
        for (i, o) in out.iter_mut().enumerate() {
            let scale = if i < 3 {
                self.counts_per_newton()
            } else {
                self.counts_per_newton_metre()
            };
            // `as` saturates and maps NaN to 0.
            *o = (v[i] * scale).round() as i32;
        }
        out
    }

    /// Quantisation step of one count: (N, N·m).
    pub fn resolution(&self) -> (f64, f64) {
        (1.0 / self.counts_per_newton(), 1.0 / self.counts_per_newton_metre())
    }
}

/// What ftloc reads from the device's `netftapi2.xml`.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceConfig {
    /// Counts to SI of the active configuration.
    pub calibration: Calibration,
    /// The force unit's name as the device wrote it (`<scfgfu>`).
    pub force_unit: String,
    /// The torque unit's name as the device wrote it (`<scfgtu>`).
    pub torque_unit: String,
    /// RDT output rate (Hz), `<comrdtrate>`, when given.
    pub rdt_rate_hz: Option<f64>,
    /// Records per datagram in buffered mode, `<comrdtbsiz>`, when given.
    pub rdt_buffer_size: Option<u32>,
    /// Serial number (`<setserial>`), when given.
    pub serial: Option<String>,
}

impl DeviceConfig {
    /// Parses `netftapi2.xml`. Only the elements named above are read; a
    /// missing `<scfgfu>`/`<scfgtu>` means the counts are per N and N·m.
    ///
    /// # Errors
    /// [`NetFtError::Xml`] when `<cfgcpf>` or `<cfgcpt>` is missing or not a
    /// positive number, or a unit is not known.
    pub fn parse_xml(xml: &str) -> Result<Self, NetFtError> {
        let document = roxmltree::Document::parse(xml).map_err(|e| NetFtError::Xml {
            element: "netftapi2.xml",
            problem: format!("not well-formed XML ({e})"),
        })?;
        let text = |tag: &str| element_text(&document, tag);
        let number = |tag: &'static str| -> Result<Option<f64>, NetFtError> {
            match text(tag) {
                None => Ok(None),
                Some(text) => text.trim().parse::<f64>().map(Some).map_err(|_| NetFtError::Xml {
                    element: tag,
                    problem: format!("`{}` is not a number", text.trim()),
                }),
            }
        };
        let required = |tag: &'static str| -> Result<f64, NetFtError> {
            number(tag)?.ok_or(NetFtError::Xml {
                element: tag,
                problem: "element missing (is this a Net F/T's netftapi2.xml?)".into(),
            })
        };
        let cpf = required("cfgcpf")?;
        let cpt = required("cfgcpt")?;
        let force_unit = text("scfgfu").map_or_else(|| "N".to_string(), |s| s.trim().to_string());
        let torque_unit = text("scfgtu").map_or_else(|| "N-m".to_string(), |s| s.trim().to_string());
        let npf = newtons_per_force_unit(&force_unit).ok_or_else(|| NetFtError::Xml {
            element: "scfgfu",
            problem: format!("unknown force unit `{force_unit}` (known: N, kN, lbf, klbf, kgf, gf, ozf)"),
        })?;
        let nmpt = newton_metres_per_torque_unit(&torque_unit).ok_or_else(|| NetFtError::Xml {
            element: "scfgtu",
            problem: format!(
                "unknown torque unit `{torque_unit}` (known: N-m, N-mm, kN-m, lbf-in, lbf-ft, kgf-cm, gf-cm, ozf-in)"
            ),
        })?;
        let calibration = Calibration::with_units(cpf, cpt, npf, nmpt).map_err(|e| NetFtError::Xml {
            element: "cfgcpf/cfgcpt",
            problem: e.to_string(),
        })?;
        let rdt_rate_hz = number("comrdtrate")?.filter(|r| r.is_finite() && *r > 0.0);
        let rdt_buffer_size = number("comrdtbsiz")?
            .filter(|b| b.is_finite() && *b >= 1.0 && *b <= 1e6)
            .map(|b| b as u32);
        let serial = text("setserial").map(|s| s.trim().to_string());
        Ok(Self {
            calibration,
            force_unit,
            torque_unit,
            rdt_rate_hz,
            rdt_buffer_size,
            serial,
        })
    }

    /// A `netftapi2.xml` document describing this configuration (what the
    /// emulator serves): the elements ftloc reads, and those other clients
    /// read (ATI's demo: `setcfgsel`, `cfgcalsel`, `cfgnam`, `cfgmr`; netft-cpp
    /// and pynetft: `prodname`).
    pub fn to_xml(&self) -> String {
        let mut s = String::from("<?xml version=\"1.0\" encoding=\"utf-8\"?>\r\n<netft>\r\n");
        let mut el = |tag: &str, value: &str| s.push_str(&format!("<{tag}>{value}</{tag}>\r\n"));
        el("prodname", "ftloc Net F/T emulator");
        el("setserial", self.serial());
        el("setcfgsel", "0");
        el("cfgnam", "ftloc emulator");
        el("cfgcalsel", "0");
        el("cfgcalsn", self.serial());
        if let Some(code) = force_unit_code(&self.force_unit) {
            el("cfgfu", &code.to_string());
        }
        el("scfgfu", &self.force_unit);
        if let Some(code) = torque_unit_code(&self.torque_unit) {
            el("cfgtu", &code.to_string());
        }
        el("scfgtu", &self.torque_unit);
        el("cfgcpf", &format!("{}", self.calibration.counts_per_force));
        el("cfgcpt", &format!("{}", self.calibration.counts_per_torque));
        el("cfgmr", &self.max_ratings());
        if let Some(r) = self.rdt_rate_hz {
            el("comrdtrate", &format!("{r}"));
        }
        if let Some(b) = self.rdt_buffer_size {
            el("comrdtbsiz", &format!("{b}"));
        }
        el("runstat", "0x00000000");
        s.push_str("</netft>\r\n");
        s
    }

    /// A `netftcalapi.xml` document (the calibration the configuration
    /// uses), with the elements clients read: `calsn`, `calpn`, the units
    /// (`calfu`/`scalfu`, `caltu`/`scaltu`), `calcpf`, `calcpt`, `calmr`.
    pub fn to_calibration_xml(&self) -> String {
        let mut s = String::from("<?xml version=\"1.0\" encoding=\"utf-8\"?>\r\n<netftCalibration>\r\n");
        let mut el = |tag: &str, value: &str| s.push_str(&format!("<{tag}>{value}</{tag}>\r\n"));
        el("calsn", self.serial());
        el("calpn", "FTLOC-EMULATED");
        el("caldt", "2026/01/01");
        if let Some(code) = force_unit_code(&self.force_unit) {
            el("calfu", &code.to_string());
        }
        el("scalfu", &self.force_unit);
        if let Some(code) = torque_unit_code(&self.torque_unit) {
            el("caltu", &code.to_string());
        }
        el("scaltu", &self.torque_unit);
        el("calcpf", &format!("{}", self.calibration.counts_per_force));
        el("calcpt", &format!("{}", self.calibration.counts_per_torque));
        el("calmr", &self.max_ratings());
        s.push_str("</netftCalibration>\r\n");
        s
    }

    /// The device's home page (`/`): what it is and where its documents are.
    pub fn to_home_html(&self) -> String {
        format!(
            "<!DOCTYPE html>\r\n<html><head><title>Net F/T (ftloc emulator)</title></head><body>\r\n\
             <h1>Net F/T</h1>\r\n<p>ftloc Net F/T emulator, serial {}, RDT on UDP port 49152 by default.</p>\r\n\
             <p>Configuration: {} and {} per count: {} counts per {}, {} counts per {}.</p>\r\n\
             <ul><li><a href=\"netftapi2.xml\">netftapi2.xml</a> (configuration)</li>\r\n\
             <li><a href=\"netftcalapi.xml\">netftcalapi.xml</a> (calibration)</li></ul>\r\n</body></html>\r\n",
            self.serial(),
            self.force_unit,
            self.torque_unit,
            self.calibration.counts_per_force,
            self.force_unit,
            self.calibration.counts_per_torque,
            self.torque_unit
        )
    }

    fn serial(&self) -> &str {
        self.serial.as_deref().unwrap_or("FTLOC-EMU")
    }

    /// Rated ranges `Fx;Fy;Fz;Tx;Ty;Tz` in the device's units: the full i32
    /// count range (the emulator saturates there).
    fn max_ratings(&self) -> String {
        let f = f64::from(i32::MAX) / self.calibration.counts_per_force;
        let t = f64::from(i32::MAX) / self.calibration.counts_per_torque;
        format!("{f};{f};{f};{t};{t};{t}")
    }
}

/// The Net F/T's code of a force unit (`cfgfu`): 1 lbf, 2 N, 3 klbf, 4 kN,
/// 5 kgf, 6 gf; `None` for another unit.
pub fn force_unit_code(unit: &str) -> Option<u8> {
    Some(match normalise(unit).as_str() {
        "lbf" | "lb" => 1,
        "n" => 2,
        "klbf" | "klb" => 3,
        "kn" => 4,
        "kgf" | "kg" => 5,
        "gf" | "g" => 6,
        _ => return None,
    })
}

/// The Net F/T's code of a torque unit (`cfgtu`): 1 lbf-in, 2 lbf-ft,
/// 3 N-m, 4 N-mm, 5 kgf-cm, 6 kN-m; `None` for another unit.
pub fn torque_unit_code(unit: &str) -> Option<u8> {
    Some(match normalise(unit).as_str() {
        "lbfin" | "lbin" | "inlb" | "inlbf" => 1,
        "lbfft" | "lbft" | "ftlb" | "ftlbf" => 2,
        "nm" => 3,
        "nmm" => 4,
        "kgfcm" | "kgcm" => 5,
        "knm" => 6,
        _ => return None,
    })
}

/// The text of the first element named `tag` (empty for an empty one).
fn element_text<'a>(document: &'a roxmltree::Document<'_>, tag: &str) -> Option<&'a str> {
    document
        .descendants()
        .find(|node| node.has_tag_name(tag))
        .map(|node| node.text().unwrap_or(""))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn units_convert_to_si() {
        assert_relative_eq!(newtons_per_force_unit("lbf").unwrap(), 4.448_221_615_260_5);
        assert_relative_eq!(
            newton_metres_per_torque_unit("lbf-in").unwrap(),
            0.112_984_829_027_616_7,
            epsilon = 1e-15
        );
        assert_relative_eq!(newton_metres_per_torque_unit("N-mm").unwrap(), 1e-3);
        assert_relative_eq!(newton_metres_per_torque_unit("Nm").unwrap(), 1.0);
        assert!(newtons_per_force_unit("furlong").is_none());
    }

    #[test]
    fn xml_elements_are_read() {
        let xml = "<?xml version=\"1.0\"?><netft><cfgcpf>1000000</cfgcpf><cfgcpt a=\"1\">1000</cfgcpt>\
                   <scfgfu>lbf</scfgfu><scfgtu>lbf-in</scfgtu><comrdtrate>7000</comrdtrate><cfgcpfx>9</cfgcpfx></netft>";
        let c = DeviceConfig::parse_xml(xml).unwrap();
        assert_relative_eq!(c.calibration.counts_per_force, 1e6);
        assert_relative_eq!(c.calibration.counts_per_torque, 1e3);
        assert_eq!(c.rdt_rate_hz, Some(7000.0));
        let w = c.calibration.to_wrench(&[1_000_000, 0, 0, 0, 0, 1000]);
        assert_relative_eq!(w.force.x, 4.448_221_615_260_5);
        assert_relative_eq!(w.torque.z, 0.112_984_829_027_616_7, epsilon = 1e-15);
        let back = DeviceConfig::parse_xml(&c.to_xml()).unwrap();
        assert_eq!(back.calibration, c.calibration);
        // A missing or non-numeric counts-per-force: the message names the element.
        for bad in [
            "<netft><cfgcpt>1</cfgcpt></netft>",
            "<netft><cfgcpf>x</cfgcpf><cfgcpt>1</cfgcpt></netft>",
        ] {
            let e = DeviceConfig::parse_xml(bad).unwrap_err().to_string();
            assert!(e.contains("cfgcpf"), "{bad}: {e}");
        }
        // Not XML at all, or cut short: said so.
        for bad in ["", "<html><body>404</body>", "cfgcpf=1"] {
            let e = DeviceConfig::parse_xml(bad).unwrap_err().to_string();
            assert!(e.contains("not well-formed XML"), "{e}");
        }
        // Entities are decoded, nested elements found.
        let c = DeviceConfig::parse_xml(
            "<netft><cfg><cfgcpf>1e6</cfgcpf><cfgcpt>1e3</cfgcpt></cfg><setserial>FT&amp;1</setserial></netft>",
        )
        .unwrap();
        assert_eq!(c.serial.as_deref(), Some("FT&1"));
    }
}
