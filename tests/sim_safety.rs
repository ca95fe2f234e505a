//! The harness never loses a user's file and never prints a wrong number: every refusal exits 2
//! with a message and leaves the disk exactly as it was (compared file by file before and after);
//! a diverged run says so and exits 3; edited shards are refused; runs stream their rows.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

mod common;

use common::{cli, line_of, refused, rejected, snapshot, temp_dir};

use std::fs;
use std::path::{Path, PathBuf};

use sac_sim::campaign::shard::ShardHeader;
use sac_sim::cli::EXIT_DIVERGED;
use sac_sim::log::Row;
use sac_sim::run::{ControllerName, RowSink, RunOptions, simulate_named};
use sac_sim::scenario::{FAULTS_TOML, LoadedScenario, PAPER_TOML};

fn variant(base: &str, from: &str, to: &str) -> String {
    assert!(base.contains(from), "{from}");
    base.replacen(from, to, 1)
}

#[test]
fn out_never_replaces_what_the_tool_did_not_write() {
    let dir = temp_dir("out");
    let scenario = dir.join("short.toml");
    fs::write(
        &scenario,
        variant(PAPER_TOML, "duration = 60.0", "duration = 0.5"),
    )
    .unwrap();
    let s = scenario.to_str().unwrap();
    // A directory holding the user's notes.
    let notes = dir.join("notes");
    fs::create_dir(&notes).unwrap();
    fs::write(notes.join("todo.txt"), "mine").unwrap();
    // A file, a symbolic link, a FIFO.
    let file = dir.join("file");
    fs::write(&file, "mine").unwrap();
    let link = dir.join("link");
    std::os::unix::fs::symlink(&notes, &link).unwrap();
    let fifo = dir.join("fifo");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    for out in [&notes, &file, &link, &fifo, &dir] {
        refused(&dir, &["--scenario", s, "--out", out.to_str().unwrap()]);
        refused(
            &dir,
            &[
                "campaign",
                "--scenario",
                FAULTS_FILE.get(&dir).to_str().unwrap(),
                "--runs",
                "1",
                "--seed",
                "1",
                "--out",
                out.to_str().unwrap(),
            ],
        );
    }
    // The directory of the scenario itself (an input of the run), even written by us before.
    let own = dir.join("own");
    assert_eq!(cli(&["--scenario", s, "--out", own.to_str().unwrap()]), 0);
    let inside = own.join("short.toml");
    fs::copy(&scenario, &inside).unwrap();
    refused(
        &dir,
        &[
            "--scenario",
            inside.to_str().unwrap(),
            "--out",
            own.to_str().unwrap(),
        ],
    );
    fs::remove_file(&inside).unwrap();
    // What it wrote before it replaces whole; an empty directory it may use.
    let before = fs::read(own.join("dsac.csv")).unwrap();
    assert_eq!(cli(&["--scenario", s, "--out", own.to_str().unwrap()]), 0);
    assert_eq!(fs::read(own.join("dsac.csv")).unwrap(), before);
    assert!(own.join(".sac-sim-output").is_file());
    let empty = dir.join("empty");
    fs::create_dir(&empty).unwrap();
    assert_eq!(cli(&["--scenario", s, "--out", empty.to_str().unwrap()]), 0);
    // Nothing left beside the outputs.
    let hidden: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
    fs::remove_dir_all(&dir).unwrap();
}

/// The faults scenario, 2 s long, written once per test directory.
struct FaultsFile;
const FAULTS_FILE: FaultsFile = FaultsFile;
impl FaultsFile {
    fn get(&self, dir: &Path) -> PathBuf {
        let file = dir.join("faults-short.toml");
        if !file.exists() {
            let toml = variant(FAULTS_TOML, "duration = 60.0", "duration = 2.0")
                .replace("nan_bursts = [[40.0, 40.01]]", "nan_bursts = [[1.0, 1.01]]");
            fs::write(&file, toml).unwrap();
        }
        file
    }
}

/// Shards of a 6-run campaign in `dir/s0`, `dir/s1`; returns their paths.
fn two_shards(dir: &Path) -> (PathBuf, PathBuf) {
    let scenario = FAULTS_FILE.get(dir);
    let (s0, s1) = (dir.join("s0"), dir.join("s1"));
    for (k, out) in [("0/2", &s0), ("1/2", &s1)] {
        assert_eq!(
            cli(&[
                "campaign",
                "--scenario",
                scenario.to_str().unwrap(),
                "--runs",
                "6",
                "--seed",
                "3",
                "--shard",
                k,
                "--out",
                out.to_str().unwrap(),
            ]),
            0
        );
    }
    (s0, s1)
}

/// Replaces the file's lines through `edit`, and optionally recomputes both digests (a careful
/// forgery) so that only the deeper checks can refuse it.
fn edit_shard(file: &Path, edit: impl Fn(&mut Vec<String>), redigest: bool) {
    let text = fs::read_to_string(file).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    edit(&mut lines);
    if redigest {
        let mut header: ShardHeader = serde_json::from_str(&lines[0]).unwrap();
        header.campaign_digest = header.meta.digest();
        lines[0] = serde_json::to_string(&header).unwrap();
        let n = lines.len() - 1;
        let body: String = lines[..n].iter().map(|l| format!("{l}\n")).collect();
        let digest = format!("{:016x}", sac_scalar::fnv1a64(body.as_bytes()));
        lines[n] = format!(
            "{{\"end\":{{\"records\":{},\"digest\":\"{digest}\"}}}}",
            n - 1
        );
    }
    fs::write(file, lines.join("\n") + "\n").unwrap();
}

#[test]
fn merge_refuses_its_own_inputs_edited_shards_and_paths_from_file_contents() {
    let dir = temp_dir("merge");
    let (s0, s1) = two_shards(&dir);
    let (a, b) = (s0.to_str().unwrap(), s1.to_str().unwrap());
    let merged = dir.join("merged");
    let m = merged.to_str().unwrap();
    // Into one of its own inputs.
    refused(&dir, &["campaign-merge", a, b, "--out", a]);
    refused(
        &dir,
        &["campaign-merge", a, b, "--out", dir.to_str().unwrap()],
    );
    // A missing shard.
    refused(&dir, &["campaign-merge", a, "--out", m]);
    // The good merge works; then edits, each on a fresh copy of shard 0.
    assert_eq!(cli(&["campaign-merge", a, b, "--out", m]), 0);
    let good = fs::read_to_string(s0.join("shard-0-of-2.jsonl")).unwrap();
    type Edit = fn(&mut Vec<String>);
    let edits: [(&str, Edit, bool); 7] = [
        (
            "a value",
            |l| l[1] = l[1].replacen("\"rms_error_m\":0.", "\"rms_error_m\":1.", 1),
            false,
        ),
        ("two records swapped", |l| l.swap(1, 2), false),
        (
            "a record removed",
            |l| {
                l.remove(2);
            },
            false,
        ),
        (
            "the seed of the campaign",
            |l| l[0] = l[0].replacen("\"seed\":3", "\"seed\":4", 1),
            false,
        ),
        // Forged consistently (digests recomputed): caught by the record checks.
        (
            "a run's seed",
            |l| l[1] = l[1].replacen("\"seed\":", "\"seed\":1", 1),
            true,
        ),
        (
            "a controller renamed",
            |l| l[1] = l[1].replacen("\"dmsac\"", "\"pid\"", 1),
            true,
        ),
        (
            "a bounded run past its bound",
            |l| l[1] = l[1].replacen("\"max_error_m\":0.", "\"max_error_m\":9.", 1),
            true,
        ),
    ];
    for (what, edit, redigest) in edits {
        fs::write(s0.join("shard-0-of-2.jsonl"), &good).unwrap();
        edit_shard(&s0.join("shard-0-of-2.jsonl"), edit, redigest);
        assert_ne!(
            fs::read_to_string(s0.join("shard-0-of-2.jsonl")).unwrap(),
            good,
            "{what}"
        );
        refused(&dir, &["campaign-merge", a, b, "--out", m]);
    }
    // Results matched by name: the controllers of a record in another order merge to the same
    // campaign (a forgery that keeps every value).
    fs::write(s0.join("shard-0-of-2.jsonl"), &good).unwrap();
    edit_shard(
        &s0.join("shard-0-of-2.jsonl"),
        |l| {
            let mut r: serde_json::Value = serde_json::from_str(&l[1]).unwrap();
            r["results"].as_array_mut().unwrap().reverse();
            l[1] = serde_json::to_string(&r).unwrap();
        },
        true,
    );
    let m2 = dir.join("merged2");
    assert_eq!(
        cli(&["campaign-merge", a, b, "--out", m2.to_str().unwrap()]),
        0
    );
    assert_eq!(
        fs::read(merged.join("campaign.json")).unwrap(),
        fs::read(m2.join("campaign.json")).unwrap()
    );
    // A forged scenario name with a path in it: without --out there is no path to derive.
    fs::write(s0.join("shard-0-of-2.jsonl"), &good).unwrap();
    for f in [s0.join("shard-0-of-2.jsonl"), s1.join("shard-1-of-2.jsonl")] {
        edit_shard(
            &f,
            |l| {
                l[0] = l[0].replacen(
                    "\"scenario\":\"faults-short\"",
                    "\"scenario\":\"../../evil\"",
                    1,
                )
            },
            true,
        );
    }
    let before = snapshot(&dir);
    assert_eq!(cli(&["campaign-merge", a, b]), 2);
    assert_eq!(snapshot(&dir), before);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn exact_arrays_absurd_magnitudes_and_unreadable_files_are_refused_with_key_and_line() {
    let cases = [
        (
            "mass = [1.5075, 1.5075]",
            "mass = [1.5, 1.5, \"junk\"]",
            "[plant] mass",
            "expected an array of 2 numbers, found 3",
        ),
        (
            "mass = [1.5075, 1.5075]",
            "mass = [1e308, 1.5075]",
            "[plant] mass",
            "(0, 1e6] kg",
        ),
        (
            "length = [4.5, 4.5]",
            "length = [1e300, 4.5]",
            "[plant] length",
            "(0, 1000] m",
        ),
        (
            "length = [4.5, 4.5]",
            "length = [1e-300, 4.5]",
            "[plant] com",
            "beyond its length",
        ),
        ("dt = 0.001", "dt = 1e-300", "[sim] dt", "[1e-7, 1] s"),
        (
            "period = 60.0",
            "period = 1e-300",
            "[trajectory] period",
            "[1e-3, 1e7] s",
        ),
        (
            "omega_n = 10.0",
            "omega_n = 1e300",
            "[reference_model] omega_n",
            "(0, 1e4] rad/s",
        ),
        (
            "gamma_pe = [120.0",
            "gamma_pe = [1e308",
            "[dmsac] gamma_pe",
            "[0, 1e12]",
        ),
        (
            "gamma_pe = [120.0",
            "gamma_pe = [1.0, 2.0, 3.0, 4.0, 120.0",
            "[dmsac] gamma_pe",
            "expected an array of at most 6 numbers",
        ),
        // Two task axes: every channel array has 2P = 4 values.
        (
            "gamma_pe = [120.0",
            "gamma_pe = [1.0, 2.0, 120.0",
            "[dmsac] gamma_pe",
            "has 6 values; with 2 task axes every channel array has 4",
        ),
    ];
    for (k, (from, to, key, what)) in cases.into_iter().enumerate() {
        let toml = variant(PAPER_TOML, from, to);
        let m = rejected(&format!("paper{k}"), &toml, &[]);
        assert!(m.contains(key) && m.contains(what), "{to}: {m}");
        let needle = if key == "[plant] com" { "com =" } else { to };
        assert!(
            m.contains(&format!("line {}", line_of(&toml, needle))),
            "{to}: {m}"
        );
    }
    // Each value in range, their product not: ω_n T = 9000 × 0.5.
    let toml = variant(
        &variant(PAPER_TOML, "omega_n = 10.0", "omega_n = 9000.0"),
        "dt = 0.001",
        "dt = 0.5",
    );
    let m = rejected("omega-dt", &toml, &[]);
    assert!(
        m.contains("[reference_model] omega_n") && m.contains("omega_n × [sim] dt"),
        "{m}"
    );
    assert!(
        m.contains(&format!("line {}", line_of(&toml, "omega_n = 9000.0"))),
        "{m}"
    );
    let faults = [
        (
            "disturbance_constant = [2.0, -1.0]",
            "disturbance_constant = [1e308, -1.0]",
            "[faults] disturbance_constant",
        ),
        (
            "payload_mass = 1.0",
            "payload_mass = 1e308",
            "[faults] payload_mass",
        ),
        (
            "mass_scale = [0.7, 1.3]",
            "mass_scale = [0.7, 1e300]",
            "[campaign] mass_scale",
        ),
        (
            "dropouts = [[20.0, 20.05]]",
            "dropouts = [[20.0, 20.05, 21.0]]",
            "[faults] dropouts",
        ),
    ];
    for (k, (from, to, key)) in faults.into_iter().enumerate() {
        if !FAULTS_TOML.contains(from) {
            panic!("{from} not in faults.toml");
        }
        let toml = variant(FAULTS_TOML, from, to);
        let m = rejected(&format!("faults{k}"), &toml, &[]);
        assert!(m.contains(key), "{to}: {m}");
        assert!(
            m.contains(&format!("line {}", line_of(&toml, to))),
            "{to}: {m}"
        );
    }
    // Files that are not scenario files: too large, a device, a FIFO (read without blocking).
    let dir = temp_dir("files");
    let big = dir.join("big.toml");
    let mut text = PAPER_TOML.to_string();
    text.push_str(&"# padding\n".repeat(110_000));
    fs::write(&big, text).unwrap();
    let fifo = dir.join("fifo.toml");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let out = dir.join("out");
    for (f, why) in [
        (big.as_path(), "more than"),
        (Path::new("/dev/zero"), "not a regular file"),
        (fifo.as_path(), "not a regular file"),
    ] {
        refused(
            &dir,
            &[
                "--scenario",
                f.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
        );
        let e = LoadedScenario::read(f).unwrap_err().to_string();
        assert!(e.contains(why), "{e}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_diverged_run_stops_says_so_and_exits_3() {
    let dir = temp_dir("diverged");
    let toml = variant(PAPER_TOML, "duration = 60.0", "duration = 2.0");
    let i = toml.find("[dmsac]").unwrap();
    let (head, tail) = toml.split_at(i);
    let tail = tail
        .replacen(
            "gamma_pe = [",
            "gamma_pe = [1e12, 1e12, 1e12, 1e12] # was [",
            1,
        )
        .replacen("sigma_e = [", "sigma_e = [0.0, 0.0, 0.0, 0.0] # was [", 1);
    let file = dir.join("wild.toml");
    fs::write(&file, format!("{head}{tail}")).unwrap();
    let out = dir.join("out");
    let code = cli(&[
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, EXIT_DIVERGED);
    let m: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let t = m["dmsac"]["diverged_at_s"].as_f64().unwrap();
    let steps = m["dmsac"]["steps"].as_u64().unwrap();
    assert!(t < 2.0 && steps < 2001, "{m}");
    // The metrics cover exactly the logged steps before it, all finite.
    let csv = fs::read_to_string(out.join("dmsac.csv")).unwrap();
    assert_eq!(csv.lines().count() as u64, steps + 1);
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
    assert!(m["dmsac"]["max_error_m"].as_f64().unwrap().is_finite());
    // The others ran to the end.
    assert!(m["dsac"]["diverged_at_s"].is_null());
    assert_eq!(m["dsac"]["steps"], 2001);
    let report = fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("DMSAC (diverged at") && report.contains("**DMSAC diverged at t ="));
    fs::remove_dir_all(&dir).unwrap();
}

/// Counts the rows a run hands to its log and drops them.
struct Counter(u64);
impl RowSink for Counter {
    fn push(&mut self, _: &Row) -> Result<(), sac_sim::Error> {
        self.0 += 1;
        Ok(())
    }
}

/// A run of 10⁷ steps keeps its memory bounded: the rows go to the log as they are computed and
/// only the figure budget stays in memory.
#[test]
fn a_ten_million_step_run_streams_its_rows() {
    let toml = variant(PAPER_TOML, "duration = 60.0", "duration = 10000.0")
        .replacen("# laps = 1 ", "laps = 167 ", 1)
        .replacen("[plant]", "[output]\nevery = 1000\n\n[plant]", 1);
    let p = LoadedScenario::parse("long.toml", "long", &toml)
        .unwrap()
        .prepare()
        .unwrap();
    assert_eq!(p.steps, 10_000_001);
    let options = RunOptions {
        faults: None,
        figure_rows: 1_000,
    };
    let mut log = Counter(0);
    let mut run = None;
    let info = allocation_counter::measure(|| {
        run = simulate_named(&p, ControllerName::Dmsac, options, Some(&mut log));
    });
    let run = run.unwrap().unwrap();
    assert_eq!(log.0, 10_001, "every 1000th step of 10⁷ + 1");
    assert_eq!(run.metrics.steps, 10_000_001);
    assert!(run.rows.len() <= 1_000 && run.figure_stride == 10_001);
    // 1 000 rows of 152 bytes and the gain table: far below what 10⁷ rows would take (1.5 GB).
    assert!(
        info.bytes_max < 512 * 1024,
        "peak heap {} bytes",
        info.bytes_max
    );
}

#[test]
fn a_refusal_about_two_keys_names_the_line_of_each() {
    // (tag, scenario, the error's own key, the keys it names too)
    let faults_plant = "mass = [1.6, 1.4]                     # [kg]";
    let cases = [
        (
            "com-over-plant-length",
            variant(
                FAULTS_TOML,
                faults_plant,
                "mass = [1.6, 1.4]\ncom = [5.0, 2.25]",
            ),
            ("faults.plant", "com = [5.0"),
            vec![("[plant] length", "length = [4.5, 4.5]")],
            "link 1's centre of mass at 5 m",
        ),
        (
            "length-under-plant-com",
            variant(
                FAULTS_TOML,
                faults_plant,
                "mass = [1.6, 1.4]\nlength = [1.0, 4.5]",
            ),
            ("faults.plant", "length = [1.0"),
            vec![("[plant] com", "com = [2.25, 2.25]")],
            "is beyond its length of 1 m",
        ),
        (
            "both-overridden",
            variant(
                FAULTS_TOML,
                faults_plant,
                "length = [1.0, 4.5]\ncom = [2.25, 2.0]",
            ),
            ("faults.plant", "com = [2.25, 2.0]"),
            vec![("[faults.plant] length", "length = [1.0")],
            "beyond its length",
        ),
        (
            "plant-com-length",
            variant(PAPER_TOML, "length = [4.5, 4.5]", "length = [1.0, 4.5]"),
            ("plant", "com = [2.25"),
            vec![("[plant] length", "length = [1.0")],
            "beyond its length of 1 m",
        ),
        (
            "faults-plant-reach",
            variant(
                FAULTS_TOML,
                faults_plant,
                "length = [2.5, 2.5]\ncom = [1.0, 1.0]",
            ),
            ("faults.plant", "length = [2.5"),
            vec![("[trajectory] side", "side = ")],
            "cannot follow the path",
        ),
        (
            "delay-vs-run",
            variant(FAULTS_TOML, "delay_steps = 1 ", "delay_steps = 99999999 "),
            ("faults", "delay_steps = 9"),
            vec![("[sim] duration", "duration = "), ("[sim] dt", "dt = ")],
            "longer than the run (60001 steps",
        ),
        (
            "omega-n-dt",
            variant(
                &variant(PAPER_TOML, "dt = 0.001", "dt = 0.1"),
                "omega_n = 10.0",
                "omega_n = 2000.0",
            ),
            ("reference_model", "omega_n = 2000"),
            vec![("[sim] dt", "dt = ")],
            "omega_n × [sim] dt",
        ),
        (
            "every-vs-run",
            format!("{PAPER_TOML}\n[output]\nevery = 70000\n"),
            ("output", "every = 70000"),
            vec![("[sim] duration", "duration = "), ("[sim] dt", "dt = ")],
            "from 1 to the run's 60001 steps",
        ),
        (
            "com-scale",
            variant(
                FAULTS_TOML,
                "# com_scale = [0.9, 1.1]",
                "com_scale = [0.9, 3.0]",
            ),
            ("campaign", "com_scale = [0.9, 3.0]"),
            vec![
                ("[plant] com", "com = [2.25, 2.25]"),
                ("[plant] length", "length = [4.5, 4.5]"),
            ],
            "beyond its length",
        ),
    ];
    for (tag, toml, (section, own), others, what) in cases {
        let e = rejected(tag, &toml, &[]);
        let own_line = line_of(&toml, own);
        let own_key = own.split(" = ").next().unwrap().trim();
        assert!(
            e.contains(&format!("line {own_line}: [{section}] {own_key}: ")),
            "{tag}: not on its own line {own_line}: {e}"
        );
        assert!(e.contains(what), "{tag}: {e}");
        for (key, text) in others {
            // The second key's line: the first line of its section that sets it.
            let section_of = key.split(']').next().unwrap().trim_start_matches('[');
            let start = line_of(&toml, &format!("[{section_of}]"));
            let line = toml
                .lines()
                .enumerate()
                .skip(start)
                .find(|(_, l)| l.starts_with(text))
                .unwrap()
                .0
                + 1;
            assert!(
                e.contains(&format!("`{key}`, line {line}")),
                "{tag}: does not name {key} at line {line}: {e}"
            );
        }
    }
}
