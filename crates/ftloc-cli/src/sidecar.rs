//! The provenance sidecar of a CSV that ftloc writes (`ftloc convert`,
//! `ftloc simulate`): the CSV stays plain (header first, no comment line)
//! so that every reader's default call takes it, and what it is goes beside
//! it in `NAME.meta.json` (docs/locate.md, "CSV written by ftloc").

use std::path::{Path, PathBuf};

use crate::exit::RuntimeFailure;

/// The sidecar of `csv`: the same name with its extension replaced by
/// `.meta.json` (`wrench.csv` → `wrench.meta.json`).
pub fn path_for(csv: &Path) -> PathBuf {
    let stem = csv
        .file_stem()
        .map_or_else(|| "log".into(), |s| s.to_string_lossy().into_owned());
    csv.with_file_name(format!("{stem}.meta.json"))
}

/// Writes `value` as the sidecar of `csv` (pretty JSON and a newline).
///
/// # Errors
/// A file that cannot be written ([`RuntimeFailure`], exit 1).
pub fn write(csv: &Path, value: &serde_json::Value) -> anyhow::Result<PathBuf> {
    let path = path_for(csv);
    let text = serde_json::to_string_pretty(value)? + "\n";
    std::fs::write(&path, text).map_err(|e| RuntimeFailure(format!("cannot write {}: {e}", path.display())))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sidecar_replaces_the_extension() {
        assert_eq!(path_for(Path::new("out/wrench.csv")), Path::new("out/wrench.meta.json"));
        assert_eq!(path_for(Path::new("run.2.csv")), Path::new("run.2.meta.json"));
        assert_eq!(path_for(Path::new("log")), Path::new("log.meta.json"));
    }
}
