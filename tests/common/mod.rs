//! What the harness's integration tests share: scratch directories, the CLI in-process, and the
//! check that a refused command changes nothing on disk.
#![allow(dead_code, clippy::unwrap_used, clippy::panic)] // each test file uses some; fixtures fail loudly

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use sac_sim::cli::main_with;
use sac_sim::scenario::LoadedScenario;

/// A fresh, empty scratch directory for `tag`, unique to this test binary and process.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "sac-{}-{tag}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// `sac-sim ARGS`, in-process; its exit code.
pub fn cli(args: &[&str]) -> i32 {
    let mut all = vec!["sac-sim"];
    all.extend_from_slice(args);
    main_with(all)
}

/// Everything under `dir`: each path with its kind and contents (a link's target).
pub fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (String, Vec<u8>)> {
    let mut all = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let m = fs::symlink_metadata(&p).unwrap();
            let entry = if m.file_type().is_symlink() {
                (
                    "link".into(),
                    fs::read_link(&p)
                        .unwrap()
                        .into_os_string()
                        .into_encoded_bytes(),
                )
            } else if m.is_dir() {
                todo.push(p.clone());
                ("dir".into(), Vec::new())
            } else if m.is_file() {
                ("file".into(), fs::read(&p).unwrap())
            } else {
                ("other".into(), Vec::new())
            };
            all.insert(p, entry);
        }
    }
    all
}

/// Runs `args` in `dir`: exit 2, nothing on disk changed.
pub fn refused(dir: &Path, args: &[&str]) {
    let before = snapshot(dir);
    assert_eq!(cli(args), 2, "{args:?}");
    assert_eq!(snapshot(dir), before, "{args:?} changed the disk");
}

/// The 1-based line of the first line of `text` that contains `needle` (which must be there).
pub fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// The library's message for the scenario `toml` (with the files `beside` it, name and text),
/// which the CLI must refuse with exit 2 and nothing written.
pub fn rejected(tag: &str, toml: &str, beside: &[(&str, &str)]) -> String {
    let dir = temp_dir(tag);
    let file = dir.join("bad.toml");
    fs::write(&file, toml).unwrap();
    for (name, text) in beside {
        fs::write(dir.join(name), text).unwrap();
    }
    let out = dir.join("out");
    refused(
        &dir,
        &[
            "--scenario",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let message = match LoadedScenario::read(&file).and_then(|s| s.prepare_any().map(|_| ())) {
        Err(e) => e.to_string(),
        Ok(()) => panic!("{tag}: the library accepted it"),
    };
    fs::remove_dir_all(&dir).unwrap();
    message
}
