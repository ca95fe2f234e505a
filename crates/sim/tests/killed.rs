//! A run killed while it writes leaves the previous output as it was, and the next run into the
//! same place cleans up what the killed one left.
#![allow(clippy::unwrap_used, clippy::panic)] // test fixtures

use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const PAPER: &str = include_str!("../scenarios/paper.toml");

fn scenario(dir: &Path, name: &str, duration: &str) -> String {
    let file = dir.join(name);
    fs::write(
        &file,
        PAPER.replacen("duration = 60.0", &format!("duration = {duration}"), 1),
    )
    .unwrap();
    file.to_str().unwrap().to_string()
}

#[test]
fn a_kill_during_the_write_keeps_the_old_output_and_the_next_run_cleans_up() {
    let exe = env!("CARGO_BIN_EXE_sac-sim");
    let dir = std::env::temp_dir().join(format!("sac-sim-killed-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out");
    let short = scenario(&dir, "short.toml", "0.5");
    let status = Command::new(exe)
        .args(["--scenario", &short, "--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let before = fs::read(out.join("dsac.csv")).unwrap();
    // Long enough to be caught while it streams its logs (half an hour of simulated time).
    let long = scenario(&dir, "long.toml", "1800.0");
    let mut child = Command::new(exe)
        .args(["--scenario", &long, "--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let partial = dir.join(format!(".out.partial-{}", child.id()));
    let started = Instant::now();
    while !partial.join("dsac.csv").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the run never started writing"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended too soon"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(50));
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    assert!(partial.exists(), "the killed run's staging is left behind");
    assert_eq!(
        fs::read(out.join("dsac.csv")).unwrap(),
        before,
        "the previous output is intact"
    );
    // The next run into the same place removes it.
    let status = Command::new(exe)
        .args(["--scenario", &short, "--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    assert!(!partial.exists());
    let names: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    fs::remove_dir_all(&dir).unwrap();
}
