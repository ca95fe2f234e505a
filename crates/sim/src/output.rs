//! Output files, written whole or not at all.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use sac_adapt::{Fuzzy, Kinematics};

use crate::run::Run;

/// Writes a run's rows as CSV (header [`CSV_HEADER`](crate::run::CSV_HEADER)).
pub fn write_csv(path: &Path, run: &Run) -> io::Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    for row in &run.rows {
        w.serialize(row)?;
    }
    w.flush()
}

/// `metrics.json`: `{ "<controller>": { …Metrics } }`; with `faulted`, each controller's object
/// also has `fault_steps` (the steps at which the controller reported a fault).
pub fn write_metrics(path: &Path, runs: &[Run], faulted: bool) -> io::Result<()> {
    let map: serde_json::Map<String, serde_json::Value> = runs
        .iter()
        .map(|r| {
            let mut v = serde_json::to_value(r.metrics)?;
            if let (true, Some(o)) = (faulted, v.as_object_mut()) {
                o.insert("fault_steps".into(), r.fault_steps.into());
            }
            Ok::<_, serde_json::Error>((r.controller.as_str().to_string(), v))
        })
        .collect::<Result<_, _>>()?;
    let mut text = serde_json::to_string_pretty(&map)?;
    text.push('\n');
    fs::write(path, text)
}

/// Points of `fuzzy-curves.csv`: the normalized input from −1.25 to 1.25.
pub const FUZZY_CURVE_POINTS: usize = 1001;

/// `fuzzy-curves.csv` (`input,exact,table`): the normalized fuzzy system's output against its
/// normalized input, exact and from the table, at [`FUZZY_CURVE_POINTS`] evenly spaced inputs.
pub fn write_fuzzy_curves<K: Kinematics<f64>>(
    path: &Path,
    fuzzy: &Fuzzy<f64, K>,
) -> io::Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(["input", "exact", "table"])?;
    for i in 0..FUZZY_CURVE_POINTS {
        let x = -1.25 + 2.5 * i as f64 / (FUZZY_CURVE_POINTS - 1) as f64;
        let (exact, table) = (fuzzy.fls().exact(x), fuzzy.table().eval(x));
        w.write_record([x.to_string(), exact.to_string(), table.to_string()])?;
    }
    w.flush()
}

/// Fills directory `dir` through `write`, atomically: everything is written into a fresh staging
/// directory beside `dir`, which replaces `dir` only when `write` has succeeded. On failure the
/// staging directory is removed and any earlier `dir` is left as it was.
pub fn write_dir_atomically(
    dir: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), String> {
    let name = dir
        .file_name()
        .ok_or_else(|| format!("output directory {} has no name", dir.display()))?
        .to_string_lossy()
        .into_owned();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent).map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    let pid = std::process::id();
    let staging = parent.join(format!(".{name}.partial-{pid}"));
    let _ = fs::remove_dir_all(&staging);
    fs::create_dir(&staging).map_err(|e| format!("cannot create {}: {e}", staging.display()))?;
    if let Err(e) = write(&staging) {
        let _ = fs::remove_dir_all(&staging);
        return Err(e);
    }
    let old = parent.join(format!(".{name}.old-{pid}"));
    let had_old = dir.exists();
    if had_old {
        fs::rename(dir, &old).map_err(|e| {
            let _ = fs::remove_dir_all(&staging);
            format!("cannot replace {}: {e}", dir.display())
        })?;
    }
    if let Err(e) = fs::rename(&staging, dir) {
        if had_old {
            let _ = fs::rename(&old, dir);
        }
        let _ = fs::remove_dir_all(&staging);
        return Err(format!("cannot create {}: {e}", dir.display()));
    }
    if had_old {
        let _ = fs::remove_dir_all(&old);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_nothing_and_keeps_the_old_directory() {
        let base = std::env::temp_dir().join(format!("sac-sim-output-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&base);
        let dir = base.join("out");
        // A failure before anything existed leaves no directory at all.
        let r = write_dir_atomically(&dir, |d| {
            fs::write(d.join("a.csv"), "half").map_err(|e| e.to_string())?;
            Err("boom".into())
        });
        assert_eq!(r, Err("boom".into()));
        assert!(!dir.exists());
        assert_eq!(
            fs::read_dir(&base).unwrap().count(),
            0,
            "no staging left behind"
        );
        // A success creates it; a later failure keeps it as it was.
        write_dir_atomically(&dir, |d| {
            fs::write(d.join("a.csv"), "v1").map_err(|e| e.to_string())
        })
        .unwrap();
        let r = write_dir_atomically(&dir, |_| Err("late".into()));
        assert!(r.is_err());
        assert_eq!(fs::read_to_string(dir.join("a.csv")).unwrap(), "v1");
        // A second success replaces it whole.
        write_dir_atomically(&dir, |d| {
            fs::write(d.join("b.csv"), "v2").map_err(|e| e.to_string())
        })
        .unwrap();
        assert!(!dir.join("a.csv").exists());
        assert_eq!(fs::read_dir(&base).unwrap().count(), 1);
        fs::remove_dir_all(&base).unwrap();
    }
}
