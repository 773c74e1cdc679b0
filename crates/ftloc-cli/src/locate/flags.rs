//! What each contact flag means, in one line: the legend printed under the
//! table for the flags that occur (docs/locate.md has the same list).

/// Every flag a contact can carry, with its one-line meaning.
pub const FLAG_MEANINGS: [(&str, &str); 13] = [
    (
        "second_contact_or_torsion",
        "the residuals or the pitch are far above a single point contact's: a second contact, a twisting \
         (soft-finger) torque, a slip, or a noise model that is too optimistic",
    ),
    (
        "outliers",
        "the robust method set aside more than 20 % of the samples (spikes, a slip, often a second contact)",
    ),
    (
        "model_mismatch",
        "the residuals were far above the sensor noise for most samples (unmodelled inertia, a sensor gain \
         error, a noise level estimated too low): the uncertainty was scaled up to match them",
    ),
    (
        "saturated",
        "a sensor axis reached 99 % of its range during the event: the point may be biased",
    ),
    (
        "few_samples",
        "fewer than 10 samples: the point and its uncertainty rest on very little data",
    ),
    (
        "decimated",
        "the event was too long to keep every sample (or, with --method paper, over 4096 samples): evenly \
         spaced samples were used",
    ),
    (
        "open_at_end",
        "the log ended inside this contact: the event may be incomplete",
    ),
    (
        "open_at_start",
        "the log started inside this contact; it was located against the quiet level after it",
    ),
    (
        "baseline_shift",
        "the wrench settled at a new level that is not this contact holding (a cable, a grasped part, a moved \
         tool); the new level is the baseline from then on",
    ),
    (
        "split",
        "this event was split from a longer one where the contact point changed (a slide, two touches with \
         no quiet between)",
    ),
    (
        "off_surface",
        "with --tool-mesh: the point the wrench fixes is far from the mesh's surface in sigma terms (a wrong mesh, \
         unit or --mesh-pose, or a second contact): it is reported as it is, not snapped to the surface",
    ),
    (
        "ambiguous_on_mesh",
        "with --tool-mesh: several surface points fit the wrench (the line of action enters a concave tool more \
         than once); the first along the force is reported",
    ),
    (
        "misses_mesh",
        "with --tool-mesh: the line of action does not enter the mesh where the force pushes in (a wrong mesh or \
         pose, or a contact off the tool)",
    ),
];

/// The meaning of `flag`, when it is a known one.
pub fn meaning(flag: &str) -> Option<&'static str> {
    FLAG_MEANINGS.iter().find(|(name, _)| *name == flag).map(|(_, m)| *m)
}

/// The legend for the flags that occur in `flags` (each once, in the order of
/// [`FLAG_MEANINGS`], unknown ones last): one line per flag, empty when no
/// flag occurs.
pub fn legend<'a>(flags: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut seen: Vec<&str> = Vec::new();
    for f in flags {
        if !seen.contains(&f) {
            seen.push(f);
        }
    }
    let mut lines: Vec<String> = FLAG_MEANINGS
        .iter()
        .filter(|(name, _)| seen.contains(name))
        .map(|(name, m)| format!("{name}: {m}"))
        .collect();
    lines.extend(
        seen.iter()
            .filter(|f| meaning(f).is_none())
            .map(|f| format!("{f}: see the flags in docs/locate.md")),
    );
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legend_lists_each_occurring_flag_once_in_a_fixed_order() {
        let lines = legend(["outliers", "open_at_end", "outliers", "model_mismatch"]);
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("outliers: "));
        assert!(lines[1].starts_with("model_mismatch: "));
        assert!(lines[2].starts_with("open_at_end: "));
        assert!(legend([]).is_empty());
        assert!(legend(["new_flag"])[0].contains("docs/locate.md"));
    }

    /// Every name the core's flags have.
    fn core_flag_names() -> Vec<String> {
        ftloc_core::ContactFlag::ALL
            .iter()
            .map(|f| f.as_str().to_owned())
            .collect()
    }

    #[test]
    fn every_core_flag_has_a_legend_entry_and_every_entry_is_documented() {
        let core = core_flag_names();
        assert!(core.len() >= 7, "{core:?}");
        for name in &core {
            assert!(
                meaning(name).is_some(),
                "flag {name} has no legend entry in FLAG_MEANINGS"
            );
        }
        let docs =
            std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/locate.md"))
                .unwrap();
        for (name, _) in FLAG_MEANINGS {
            assert!(
                docs.contains(&format!("| `{name}` |")),
                "flag {name} is not in docs/locate.md's table"
            );
        }
    }

    #[test]
    fn meanings_are_one_line_and_unique() {
        for (i, (name, m)) in FLAG_MEANINGS.iter().enumerate() {
            assert!(!m.contains('\n') && !m.contains("  "), "{name}: {m}");
            assert!(FLAG_MEANINGS[..i].iter().all(|(n, _)| n != name), "{name} twice");
        }
    }
}
