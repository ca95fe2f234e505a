//! Hostile inputs on the robot, path and output surfaces of `sac-sim`: every file a command reads
//! is protected from its `--out`, robot files are parsed within fixed bounds, the CSV-size check
//! bounds what a run writes, every refusal names its file, line and the thing that is wrong, and
//! a task space the robot cannot track is refused before it runs.
//!
//! The commands run as the real binary, so that exit codes and messages are the user's.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use sac_sim::robot::urdf::{
    MAX_ATTRIBUTE_BYTES, MAX_XML_DEPTH, MAX_XML_ELEMENTS, UrdfOptions, UrdfRobot,
};
use sac_sim::scenario::LoadedScenario;

// The workspace's test helpers: the snapshot of a tree, the line of a needle.
#[path = "../../../tests/common/mod.rs"]
mod common;
use common::{line_of, snapshot};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh scratch directory for `tag`.
fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sac-inputs-{tag}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// `--scenario SCENARIO --out OUT`.
fn run_args<'a>(scenario: &'a Path, out: &'a Path) -> Vec<&'a OsStr> {
    vec![
        OsStr::new("--scenario"),
        scenario.as_os_str(),
        OsStr::new("--out"),
        out.as_os_str(),
    ]
}

/// `sac-sim ARGS` as a process.
fn sac_sim<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sac-sim"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `args` exit 2 with a message containing every one of `wanted`, and nothing under `dir`
/// changes; the message.
fn refused<S: AsRef<OsStr>>(dir: &Path, args: &[S], wanted: &[&str]) -> String {
    let before = snapshot(dir);
    let out = sac_sim(args);
    let message = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{message}");
    assert_eq!(
        snapshot(dir),
        before,
        "the refused command changed the disk: {message}"
    );
    for w in wanted {
        assert!(message.contains(w), "`{w}` not in: {message}");
    }
    message
}

/// The shipped planar3 scenario with its robot file named `urdf`, `duration` seconds long, and
/// the replacements `edits` (each `from` must be in it).
fn planar3(urdf: &str, duration: f64, edits: &[(&str, &str)]) -> String {
    let text = fs::read_to_string(crate_dir().join("scenarios/planar3.toml")).unwrap();
    let mut text = text
        .replace("\"../robots/planar3.urdf\"", &format!("{urdf:?}"))
        .replace("duration = 60.0", &format!("duration = {duration}"));
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    text
}

fn planar3_urdf() -> &'static str {
    sac_sim::robot::urdf::shipped("planar3").unwrap()
}

/// The library's message for a scenario (the robot file read from `dir`).
fn library_error(file: &Path) -> String {
    match LoadedScenario::read(file).and_then(|s| s.prepare_any().map(drop)) {
        Err(e) => e.to_string(),
        Ok(()) => panic!("{}: accepted", file.display()),
    }
}

#[test]
fn an_output_directory_holding_a_file_the_command_reads_is_refused() {
    let dir = scratch("inputs");
    let out = dir.join("out");
    // An earlier output, into which the user then saved the robot file the scenario reads.
    let first = dir.join("first.toml");
    fs::write(&first, planar3("robot.urdf", 0.02, &[])).unwrap();
    fs::write(dir.join("robot.urdf"), planar3_urdf()).unwrap();
    let o = sac_sim(&run_args(&first, &out));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    fs::write(out.join("robot.urdf"), planar3_urdf()).unwrap();
    // A short run, a two-candidate tune, a two-run campaign of the same file.
    let tuned = planar3("out/robot.urdf", 0.02, &[("budget = 400", "budget = 2")])
        + "\n[campaign]\nmass_scale = [0.9, 1.1]\n";
    let scenario = dir.join("s.toml");
    fs::write(&scenario, &tuned).unwrap();
    let commands: [&[&str]; 3] = [
        &[],
        &["tune", "--controller", "dsac"],
        &["campaign", "--runs", "2", "--seed", "1"],
    ];
    for command in commands {
        let mut args: Vec<&OsStr> = command.iter().map(OsStr::new).collect();
        args.extend(run_args(&scenario, &out));
        refused(
            &dir,
            &args,
            &["out/robot.urdf", "a file this command reads"],
        );
        // The same command into another directory runs: the refusal was the robot file's.
        let elsewhere = dir.join(format!("elsewhere-{}", command.len()));
        let last = args.len() - 1;
        args[last] = elsewhere.as_os_str();
        let o = sac_sim(&args);
        assert_eq!(o.status.code(), Some(0), "{command:?}: {}", stderr(&o));
    }
    // A symbolic link to the robot file inside the output is refused too (it would be deleted).
    fs::remove_file(out.join("robot.urdf")).unwrap();
    std::os::unix::fs::symlink(dir.join("robot.urdf"), out.join("robot.urdf")).unwrap();
    refused(
        &dir,
        &run_args(&scenario, &out),
        &["a file this command reads"],
    );
    // And an output that is the robot file's directory's parent.
    refused(&dir, &run_args(&scenario, &dir), &["refusing"]);
    fs::remove_dir_all(&dir).unwrap();
}

/// A robot of one link `rod` on a hinge, with `extra` inside `<robot>` after it.
fn pendulum(extra: &str) -> String {
    format!(
        r#"<robot name="pendulum">
  <link name="base"/>
  <link name="rod">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0834" iyz="0" izz="0.0834"/>
    </inertial>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="base"/> <child link="rod"/> <axis xyz="0 1 0"/>
  </joint>
{extra}</robot>"#
    )
}

fn parse(text: &str) -> Result<UrdfRobot, sac_sim::robot::urdf::UrdfError> {
    UrdfRobot::parse(text, &UrdfOptions::new("rod"))
}

#[test]
fn robot_files_are_parsed_within_fixed_bounds() {
    assert!(parse(&pendulum("")).is_ok());
    // Nesting: the deepest allowed parses (urdf-rs ignores `<gazebo>`), one deeper is refused
    // at its line, and so are the nestings that used to overflow the stack or take gigabytes.
    let nest = |depth: usize| {
        format!(
            "{}\n{}",
            "<gazebo>".repeat(depth),
            "</gazebo>".repeat(depth)
        )
    };
    assert!(parse(&pendulum(&nest(MAX_XML_DEPTH - 1))).is_ok());
    let e = parse(&pendulum(&nest(MAX_XML_DEPTH))).unwrap_err();
    // The pendulum's own 12 lines, then the nesting, its innermost element on line 13.
    assert_eq!((e.key.as_str(), e.line), ("robot", Some(13)), "{e}");
    assert!(e.message.contains("nested more than 32 deep"), "{e}");
    for depth in [16_000, 60_000] {
        let text = pendulum(&nest(depth));
        assert!(text.len() < 1 << 20);
        let e = parse(&text).unwrap_err();
        assert!(e.message.contains("nested more than"), "{e}");
    }
    // Element count.
    let many = |n: usize| "<gazebo/>".repeat(n);
    // The pendulum has 11 elements of its own.
    assert!(parse(&pendulum(&many(MAX_XML_ELEMENTS - 11))).is_ok());
    let e = parse(&pendulum(&many(MAX_XML_ELEMENTS - 10))).unwrap_err();
    assert!(e.message.contains("more than 20000 XML elements"), "{e}");
    // Attribute length, and a long name, which no message echoes whole.
    let long = "m".repeat(MAX_ATTRIBUTE_BYTES);
    assert!(
        parse(&pendulum(&format!(
            "<gazebo><mesh filename=\"{long}\"/></gazebo>"
        )))
        .is_ok()
    );
    let e = parse(&pendulum(&format!(
        "<gazebo><mesh filename=\"{long}x\"/></gazebo>"
    )))
    .unwrap_err();
    assert!(e.message.contains("4097 bytes long"), "{e}");
    let huge = "n".repeat(500_000);
    let e = parse(&pendulum("").replace("\"pendulum\"", &format!("\"{huge}\""))).unwrap_err();
    assert!(e.to_string().len() < 400, "{} bytes", e.to_string().len());
    assert_eq!(e.line, Some(1));
}

#[test]
fn a_robot_file_has_one_robot_root_and_no_declarations() {
    let text = pendulum("");
    for (bad, wanted, line) in [
        (
            text.replace("<robot ", "<robott ")
                .replace("</robot>", "</robott>"),
            "the root element is `<robott>`",
            1,
        ),
        (
            format!("{text}\n{text}"),
            "a second root element `<robot>` after `</robot>`",
            14,
        ),
        (
            format!("<!DOCTYPE robot [<!ENTITY a \"b\">]>\n{text}"),
            "`<!DOCTYPE>`",
            1,
        ),
    ] {
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.line, Some(line), "{e}");
        assert!(e.message.contains(wanted), "{e}");
    }
}

#[test]
fn malformed_numbers_name_their_element_attribute_and_line() {
    let text = pendulum("");
    for (from, to, key, wanted) in [
        (
            "<mass value=\"1\"/>",
            "<mass value=\"1.0kg\"/>",
            "link[rod].inertial.mass",
            "attribute `value` of `<mass>` is \"1.0kg\", which is not a number",
        ),
        (
            "<origin xyz=\"0.5 0 0\"/>",
            "<origin xyz=\"0.5 0\"/>",
            "link[rod].inertial.origin.xyz",
            "is \"0.5 0\", which is not three numbers",
        ),
        (
            "<axis xyz=\"0 1 0\"/>",
            "<axis xyz=\"0 one 0\"/>",
            "joint[hinge].axis",
            "which is not three numbers",
        ),
        (
            "ixy=\"0\"",
            "ixy=\"zero\"",
            "link[rod].inertial.inertia",
            "attribute `ixy` of `<inertia>`",
        ),
        (
            "<axis xyz=\"0 1 0\"/>",
            "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"lots\" velocity=\"1\"/>",
            "joint[hinge].limit",
            "attribute `effort` of `<limit>`",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = text.replacen(from, to, 1);
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.key, key, "{e}");
        assert_eq!(e.line, Some(line_of(&bad, to)), "{e}");
        assert!(e.message.contains(wanted), "{e}");
    }
}

#[test]
fn refusals_name_the_robot_file_the_scenario_line_and_what_is_supported() {
    let dir = scratch("words");
    let scenario = dir.join("s.toml");
    let urdf_line = |toml: &str| format!("line {}", line_of(toml, "urdf ="));
    // A robot file that is a directory is a robot file, named with the scenario's line.
    fs::create_dir(dir.join("robot.urdf")).unwrap();
    let toml = planar3("robot.urdf", 0.02, &[]);
    fs::write(&scenario, &toml).unwrap();
    let m = library_error(&scenario);
    assert!(
        m.starts_with("robot file ")
            && m.contains("a robot file must be a URDF (XML) file")
            && m.contains(&urdf_line(&toml)),
        "{m}"
    );
    fs::remove_dir(dir.join("robot.urdf")).unwrap();
    // A bad value in it: the robot file's line, element and attribute, and the scenario's line.
    let urdf = planar3_urdf().replacen("<mass value=\"1.005\"/>", "<mass value=\"1,005\"/>", 1);
    fs::write(dir.join("robot.urdf"), &urdf).unwrap();
    let m = library_error(&scenario);
    assert!(
        m.starts_with(&format!(
            "robot file {}, line {}: `link[link1].inertial.mass`: attribute `value`",
            dir.join("robot.urdf").display(),
            line_of(&urdf, "1,005")
        )) && m.contains(&urdf_line(&toml)),
        "{m}"
    );
    // More than 7 joints: what is supported.
    let mut eight = String::from("<robot name=\"eight\"><link name=\"l0\"/>");
    for i in 1..=8 {
        eight.push_str(&format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\
             <joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"1 0 0\"/><axis xyz=\"0 0 1\"/></joint>",
            i - 1
        ));
    }
    eight.push_str("</robot>");
    fs::write(dir.join("robot.urdf"), &eight).unwrap();
    let toml8 = planar3(
        "robot.urdf",
        0.02,
        &[("tip_link = \"tool\"", "tip_link = \"l8\"")],
    );
    fs::write(&scenario, &toml8).unwrap();
    let m = library_error(&scenario);
    assert!(
        m.contains("has 8 moving joints") && m.contains("more than 7 are not supported"),
        "{m}"
    );
    // A 500 kB tip link is not echoed whole.
    let huge = "t".repeat(500_000);
    fs::write(dir.join("robot.urdf"), planar3_urdf()).unwrap();
    fs::write(
        &scenario,
        planar3("robot.urdf", 0.02, &[("\"tool\"", &format!("\"{huge}\""))]),
    )
    .unwrap();
    let m = library_error(&scenario);
    assert!(
        m.contains("no link named") && m.len() < 600,
        "{} bytes",
        m.len()
    );
    // A campaign of a URDF robot whose heaviest draw is beyond the bounds: the key's line, and
    // nothing written.
    let toml = format!("{toml}\n[campaign]\nmass_scale = [1.0, 1e6]\n");
    fs::write(&scenario, &toml).unwrap();
    let c = dir.join("c");
    let args = [
        OsStr::new("campaign"),
        OsStr::new("--scenario"),
        scenario.as_os_str(),
        OsStr::new("--runs"),
        OsStr::new("2"),
        OsStr::new("--seed"),
        OsStr::new("1"),
        OsStr::new("--out"),
        c.as_os_str(),
    ];
    refused(
        &dir,
        &args,
        &[
            "[campaign] mass_scale",
            "the high end of the range gives link 1 a mass of",
            &format!("line {}", line_of(&toml, "mass_scale =")),
        ],
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_plane_has_exactly_two_vectors() {
    let dir = scratch("plane");
    let scenario = dir.join("s.toml");
    let text = fs::read_to_string(crate_dir().join("scenarios/puma560.toml"))
        .unwrap()
        .replace(
            "../robots/",
            &format!("{}/", crate_dir().join("robots").display()),
        );
    let from = "plane = [[0.0, 1.0, 0.0], [-0.6, 0.0, 0.8]]";
    assert!(text.contains(from));
    let toml = text.replacen(
        from,
        "plane = [[0.0, 1.0, 0.0], [-0.6, 0.0, 0.8], [1.0, 0.0, 0.0]]",
        1,
    );
    fs::write(&scenario, &toml).unwrap();
    let m = match LoadedScenario::read(&scenario) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a third plane vector was accepted"),
    };
    assert!(
        m.contains("expected an array of 2 arrays of 3 numbers, found 3 elements")
            && m.contains(&format!("line {}", line_of(&toml, "plane ="))),
        "{m}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn a_scenario_in_a_directory_whose_name_is_not_utf8_finds_its_robot() {
    use std::os::unix::ffi::OsStrExt as _;
    let dir = scratch("utf8");
    let odd = dir.join(OsStr::from_bytes(b"caf\xe9"));
    fs::create_dir(&odd).unwrap();
    fs::write(odd.join("robot.urdf"), planar3_urdf()).unwrap();
    let scenario = odd.join("s.toml");
    fs::write(&scenario, planar3("robot.urdf", 0.02, &[])).unwrap();
    let out = odd.join("out");
    let o = sac_sim(&run_args(&scenario, &out));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.join("dsac.csv").is_file());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_size_check_bounds_the_csv_logs_a_run_writes() {
    let dir = scratch("size");
    let robots = crate_dir().join("robots");
    let panda = fs::read_to_string(crate_dir().join("scenarios/panda.toml"))
        .unwrap()
        .replace("../robots/", &format!("{}/", robots.display()))
        .replace("duration = 40.0", "duration = 0.3");
    assert!(panda.contains("duration = 0.3"));
    let paper_every = sac_sim::scenario::PAPER_TOML.replace("duration = 60.0", "duration = 0.5")
        + "\n[output]\nevery = 3\n";
    for (name, toml, columns) in [
        // The Panda's URDF has effort limits: its rows end with the applied torques.
        ("panda", panda.clone(), 1 + 4 * 7 + 6 * 3),
        ("paper", paper_every, 1 + 3 * 2 + 6 * 2),
    ] {
        let file = dir.join(format!("{name}.toml"));
        fs::write(&file, &toml).unwrap();
        let loaded = LoadedScenario::read(&file).unwrap();
        let p = loaded.prepare_any().unwrap();
        let (bound, rows, cols) = (
            p.layout().max_log_bytes(p.logged_rows()),
            p.logged_rows(),
            p.layout().columns(),
        );
        assert_eq!(cols, columns);
        let out = dir.join(format!("{name}-out"));
        let o = sac_sim(&run_args(&file, &out));
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        for csv in ["dsac.csv", "dmsac.csv", "fuzzy.csv"] {
            let Ok(text) = fs::read_to_string(out.join(csv)) else {
                continue;
            };
            assert_eq!(text.lines().count() as u64, rows + 1, "{name} {csv}");
            let written = text.len() as u64;
            assert!(written <= bound, "{name} {csv}: {written} > {bound}");
            // Each row within 25 bytes a column: 24 for the longest number, 1 for its separator.
            for row in text.lines().skip(1) {
                assert!(row.len() < 25 * columns, "{row}");
            }
        }
    }
    // A Panda run of 3 million steps: 47 columns at up to 25 bytes is more than 2 GiB, which
    // the check refuses before anything runs (320 bytes a row would have let it through).
    let long = panda.replace("duration = 0.3", "duration = 3000.0");
    let file = dir.join("long.toml");
    fs::write(&file, &long).unwrap();
    let out = dir.join("long-out");
    let m = refused(
        &dir,
        &[
            OsStr::new("--scenario"),
            file.as_os_str(),
            OsStr::new("--controller"),
            OsStr::new("dsac"),
            OsStr::new("--out"),
            out.as_os_str(),
        ],
        &[
            "[sim] duration",
            "at most 1175 bytes a row",
            "[output] every = 2",
        ],
    );
    assert!(
        m.contains(&format!("line {}", line_of(&long, "duration ="))),
        "{m}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn task_spaces_the_robot_cannot_track_are_refused() {
    let dir = scratch("task");
    let scenario = dir.join("s.toml");
    fs::write(dir.join("robot.urdf"), planar3_urdf()).unwrap();
    let spatial = [
        (
            "task_axes = [\"x\", \"y\"]",
            "task_axes = [\"x\", \"y\", \"z\"]",
        ),
        ("center = [4.0, 1.0]", "center = [4.0, 1.0, 0.0]"),
    ];
    // (edits of the scenario, the line refused, what the message says)
    type Case<'a> = (Vec<(&'a str, &'a str)>, &'a str, &'a str);
    let cases: [Case; 3] = [
        // A planar arm asked to track z: its tip never moves along z.
        (
            spatial.to_vec(),
            "task_axes =",
            "cannot move its tip along z in any configuration",
        ),
        // A path whose start is reachable but whose first side leaves the reach of 9 m: from
        // (5, −2) towards (9, −2), out of reach once x > √77 = 8.775 m, at t = 15 s × 3.775 / 4.
        (
            vec![
                ("center = [4.0, 1.0]", "center = [7.0, 0.0]"),
                (
                    "start_corner = \"lower-right\"",
                    "start_corner = \"lower-left\"",
                ),
                ("side = 6.0", "side = 4.0"),
            ],
            "center =",
            "the path leaves the robot's reach at t = ",
        ),
        // The start out of reach from every seed: the path's fault.
        (
            vec![("center = [4.0, 1.0]", "center = [40.0, 1.0]")],
            "center =",
            "the path's start (43.0000, -2.0000) m (t = 0 s) is out of reach",
        ),
    ];
    for (edits, line, wanted) in cases {
        let toml = planar3("robot.urdf", 0.02, &edits);
        fs::write(&scenario, &toml).unwrap();
        let out = dir.join("out");
        let args = run_args(&scenario, &out);
        let m = refused(
            &dir,
            &args,
            &[wanted, &format!("line {}", line_of(&toml, line))],
        );
        if let Some((_, after)) = m.split_once("reach at t = ") {
            let t: f64 = after.split(' ').next().unwrap().parse().unwrap();
            let crossing = 15.0 * (77f64.sqrt() - 5.0) / 4.0;
            assert!(
                t > crossing && t < crossing + 60.0 / 512.0 + 1e-3,
                "{t}: {m}"
            );
        }
    }
    // Two joints (the chain to link 2) cannot track three axes.
    let mut edits = spatial.to_vec();
    edits.push(("tip_link = \"tool\"", "tip_link = \"link2\""));
    edits.push(("q0 = [-0.9, 1.2, 0.8]", "q0 = [-0.9, 1.2]"));
    let toml = planar3("robot.urdf", 0.02, &edits);
    fs::write(&scenario, &toml).unwrap();
    let m = library_error(&scenario);
    assert!(
        m.contains("[plant] task_axes")
            && m.contains("has 2 moving joint(s) and cannot track 3 task axes")
            && m.contains(&format!("line {}", line_of(&toml, "task_axes ="))),
        "{m}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// A prepared scenario's warnings.
fn warnings(loaded: &LoadedScenario) -> Vec<String> {
    loaded.prepare_any().unwrap().warnings().to_vec()
}

#[test]
fn a_path_through_a_singularity_runs_with_a_warning_naming_where() {
    let dir = scratch("singular");
    fs::write(dir.join("robot.urdf"), planar3_urdf()).unwrap();
    // A circle of 2 m about (7, 0), started at (5, 0) and going round anticlockwise: half a lap
    // (30 s) later it touches (9, 0), the end of the arm's 9 m reach, where the arm is stretched
    // straight and cannot move its tip radially.
    let circle = [
        ("shape = \"square\"", "shape = \"circle\""),
        ("side = 6.0", "radius = 2.0"),
        ("center = [4.0, 1.0]", "center = [7.0, 0.0]"),
        (
            "start_corner = \"lower-right\"",
            "start_angle = 3.141592653589793",
        ),
    ];
    let scenario = dir.join("s.toml");
    fs::write(&scenario, planar3("robot.urdf", 0.02, &circle)).unwrap();
    let loaded = LoadedScenario::read(&scenario).unwrap();
    let warnings = warnings(&loaded);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("near a singularity at t = 30.000 s, at (9.0000, 0.0000) m"),
        "{warnings:?}"
    );
    // A circle well inside the reach has none.
    let inside = [
        ("shape = \"square\"", "shape = \"circle\""),
        ("side = 6.0", "radius = 2.0"),
        ("center = [4.0, 1.0]", "center = [5.0, 0.0]"),
        (
            "start_corner = \"lower-right\"",
            "start_angle = 3.141592653589793",
        ),
    ];
    fs::write(&scenario, planar3("robot.urdf", 0.02, &inside)).unwrap();
    let loaded = LoadedScenario::read(&scenario).unwrap();
    assert!(self::warnings(&loaded).is_empty());
    // The command line prints it before the results and runs.
    fs::write(&scenario, planar3("robot.urdf", 0.02, &circle)).unwrap();
    let out = dir.join("out");
    let o = sac_sim(&run_args(&scenario, &out));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: scenario"), "{}", stderr(&o));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_shipped_robot_scenarios_prepare_without_warnings() {
    for name in ["planar3", "puma560", "puma560-circle", "panda", "board"] {
        let file = crate_dir().join(format!("scenarios/{name}.toml"));
        let loaded = LoadedScenario::read(&file).unwrap();
        let warnings = warnings(&loaded);
        assert!(warnings.is_empty(), "{name}: {warnings:?}");
    }
}
