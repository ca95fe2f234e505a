//! A run killed while it writes leaves the previous output as it was, and the next run into the
//! same place cleans up what the killed one left. A signal it can catch (SIGINT, SIGTERM,
//! SIGHUP) leaves nothing behind at all: every writing command stops, removes its staging,
//! says so in one line and exits 128 + the signal, the directory exactly as it was.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

const PAPER: &str = include_str!("../scenarios/paper.toml");
const FAULTS: &str = include_str!("../scenarios/faults.toml");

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
    let long = scenario(&dir, "long.toml", "1200.0");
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

/// A fresh scratch directory for `tag`.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sac-sim-signal-{tag}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every file and directory under `dir` with its contents.
fn tree(dir: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut all = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if fs::symlink_metadata(&p).unwrap().is_dir() {
                todo.push(p.clone());
                all.insert(p, None);
            } else {
                all.insert(p.clone(), Some(fs::read(&p).unwrap()));
            }
        }
    }
    all
}

/// `sac-sim ARGS`, run to the end; its status.
fn sac_sim(args: &[&str]) -> ExitStatus {
    Command::new(env!("CARGO_BIN_EXE_sac-sim"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap()
}

/// `sac-sim ARGS` started, its stderr piped.
fn start(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_sac-sim"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Sends `signal` (`INT`, `TERM`, `HUP`) to `child`, as a shell's `kill` or a scheduler does.
fn send(child: &Child, signal: &str) {
    let sent = Command::new("kill")
        .args(["-s", signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success(), "kill -s {signal}");
}

/// Waits until `path` exists while `child` runs.
fn wait_for(child: &mut Child, path: &Path) {
    let started = Instant::now();
    while !path.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the command ended before it wrote {}",
            path.display()
        );
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the command never wrote {}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Waits for `child` to end (at most a minute): its status, its stderr, how long it took.
fn finish(mut child: Child) -> (ExitStatus, String, Duration) {
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
            return (status, err, started.elapsed());
        }
        if started.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("the command did not stop within a minute of the signal");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The exit code and the name of a signal `kill -s` knows.
fn expected(signal: &str) -> (i32, String) {
    let code = match signal {
        "INT" => 130,
        "TERM" => 143,
        "HUP" => 129,
        other => panic!("{other}"),
    };
    (code, format!("interrupted by SIG{signal}"))
}

/// The one line of a command stopped by `signal`, and its exit code.
fn assert_stopped(signal: &str, status: ExitStatus, err: &str) {
    let (code, name) = expected(signal);
    assert_eq!(status.code(), Some(code), "{signal}: {err}");
    assert_eq!(err.lines().count(), 1, "{signal}: one line: {err}");
    assert!(
        err.starts_with(&name) && err.contains("nothing was changed"),
        "{signal}: {err}"
    );
}

#[test]
fn each_caught_signal_stops_a_run_removes_its_staging_and_changes_nothing() {
    let dir = scratch("run");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let short = scenario(&dir, "short.toml", "0.5");
    assert!(sac_sim(&["--scenario", &short, "--out", o]).success());
    let long = scenario(&dir, "long.toml", "1200.0");
    let before = tree(&dir);
    for signal in ["INT", "TERM", "HUP"] {
        let mut child = start(&["--scenario", &long, "--out", o]);
        let partial = dir.join(format!(".out.partial-{}", child.id()));
        // Inside the first controller's run, its log streaming.
        wait_for(&mut child, &partial.join("dsac.csv"));
        std::thread::sleep(Duration::from_millis(100));
        send(&child, signal);
        let (status, err, took) = finish(child);
        eprintln!("SIG{signal}: the run stopped and cleaned up in {took:?}");
        assert_stopped(signal, status, &err);
        assert!(took < Duration::from_secs(5), "SIG{signal}: {took:?}");
        assert_eq!(tree(&dir), before, "SIG{signal} changed the directory");
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn signals_during_the_cleanup_do_not_cut_it_short() {
    let dir = scratch("again");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let short = scenario(&dir, "short.toml", "0.5");
    assert!(sac_sim(&["--scenario", &short, "--out", o]).success());
    let long = scenario(&dir, "long.toml", "1200.0");
    let before = tree(&dir);
    let mut child = start(&["--scenario", &long, "--out", o]);
    let partial = dir.join(format!(".out.partial-{}", child.id()));
    wait_for(&mut child, &partial.join("dsac.csv"));
    std::thread::sleep(Duration::from_millis(100));
    // Ctrl-C, then Ctrl-C again and again (and a TERM or two) until it has ended.
    send(&child, "INT");
    let mut sent = 1;
    while child.try_wait().unwrap().is_none() && sent < 200 {
        let _ = Command::new("kill")
            .args([
                "-s",
                if sent % 3 == 0 { "TERM" } else { "INT" },
                &child.id().to_string(),
            ])
            .stderr(Stdio::null())
            .status();
        sent += 1;
    }
    let (status, err, _) = finish(child);
    assert!(
        matches!(status.code(), Some(130 | 143)),
        "{status:?}: {err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(tree(&dir), before, "{sent} signals");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_signal_at_any_moment_leaves_the_old_output_or_the_new_one_whole() {
    let dir = scratch("swap");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let a = scenario(&dir, "a.toml", "0.3");
    let b = scenario(&dir, "b.toml", "0.4");
    // The two outputs, whole.
    let mut whole = BTreeMap::new();
    let mut took = Duration::ZERO;
    for s in [&b, &a] {
        let started = Instant::now();
        assert!(sac_sim(&["--scenario", s, "--out", o]).success());
        took = took.max(started.elapsed());
        whole.insert(s.clone(), tree(&dir));
    }
    // `out` holds a's; each round writes the other one and is signalled somewhere in its run,
    // from its start to past its end (the swap included).
    let mut current = a.clone();
    let (mut stopped, mut completed, mut early) = (0, 0, 0);
    let rounds = 12_u32;
    for round in 0..rounds {
        let next = if current == a { b.clone() } else { a.clone() };
        let child = start(&["--scenario", &next, "--out", o]);
        std::thread::sleep(took * round / (rounds - 2));
        send_if_running(&child, "INT");
        let (status, err, _) = finish(child);
        match status.code() {
            Some(0) => {
                assert_eq!(
                    tree(&dir),
                    whole[&next],
                    "round {round}: exit 0, not the new output"
                );
                completed += 1;
                current = next;
            }
            Some(130) => {
                assert_stopped("INT", status, &err);
                assert_eq!(
                    tree(&dir),
                    whole[&current],
                    "round {round}: 130, not the old output"
                );
                stopped += 1;
            }
            // Signalled before it could install its handler (the default action ends it): that
            // is before it touched anything.
            None if std::os::unix::process::ExitStatusExt::signal(&status) == Some(2) => {
                assert_eq!(
                    tree(&dir),
                    whole[&current],
                    "round {round}: ended by the signal, not the old output"
                );
                early += 1;
            }
            other => panic!("round {round}: {other:?}: {err}"),
        }
    }
    eprintln!("{stopped} rounds stopped, {completed} completed, {early} ended before start-up");
    assert!(stopped > 0, "no round was stopped");
    fs::remove_dir_all(&dir).unwrap();
}

/// [`send`], unless `child` has ended.
fn send_if_running(child: &Child, signal: &str) {
    let _ = Command::new("kill")
        .args(["-s", signal, &child.id().to_string()])
        .stderr(Stdio::null())
        .status();
}

/// The faults scenario for `duration` seconds.
fn faults(dir: &Path, duration: &str) -> String {
    let file = dir.join("faults.toml");
    fs::write(
        &file,
        FAULTS.replacen("duration = 60.0", &format!("duration = {duration}"), 1),
    )
    .unwrap();
    file.to_str().unwrap().to_string()
}

#[test]
fn a_slurm_time_limit_stops_a_campaign_shard_and_changes_nothing() {
    let dir = scratch("shard");
    let scenario = faults(&dir, "60.0");
    let out = dir.join("shard-1");
    let o = out.to_str().unwrap();
    let campaign = |runs: &str| {
        vec![
            "campaign".to_string(),
            "--scenario".into(),
            scenario.clone(),
            "--runs".into(),
            runs.into(),
            "--seed".into(),
            "7".into(),
            "--shard".into(),
            "1/4".into(),
            "--jobs".into(),
            "2".into(),
            "--out".into(),
            o.into(),
        ]
    };
    let args = campaign("8");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert!(sac_sim(&args).success());
    let before = tree(&dir);
    // An array task of a long campaign, at its time limit: SIGTERM.
    let args = campaign("400000");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut child = start(&args);
    let partial = dir.join(format!(".shard-1.partial-{}", child.id()));
    wait_for(&mut child, &partial.join("shard-1-of-4.jsonl"));
    std::thread::sleep(Duration::from_millis(500));
    send(&child, "TERM");
    let (status, err, took) = finish(child);
    eprintln!("SIGTERM: the shard stopped and cleaned up in {took:?}");
    assert_stopped("TERM", status, &err);
    assert!(took < Duration::from_secs(5), "{took:?}");
    assert_eq!(tree(&dir), before);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_tune_changes_nothing() {
    let dir = scratch("tune");
    let scenario = faults(&dir, "2.0");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    // What is there: an earlier output of this tool (a run's).
    let short = self::scenario(&dir, "short.toml", "0.3");
    assert!(sac_sim(&["--scenario", &short, "--out", o]).success());
    let before = tree(&dir);
    let mut child = start(&[
        "tune",
        "--scenario",
        &scenario,
        "--controller",
        "dsac",
        "--budget",
        "1000000",
        "--jobs",
        "2",
        "--out",
        o,
    ]);
    let partial = dir.join(format!(".out.partial-{}", child.id()));
    wait_for(&mut child, &partial);
    std::thread::sleep(Duration::from_millis(500));
    send(&child, "INT");
    let (status, err, took) = finish(child);
    eprintln!("SIGINT: the tune stopped and cleaned up in {took:?}");
    assert_stopped("INT", status, &err);
    assert!(took < Duration::from_secs(5), "{took:?}");
    assert_eq!(tree(&dir), before);
    fs::remove_dir_all(&dir).unwrap();
}
