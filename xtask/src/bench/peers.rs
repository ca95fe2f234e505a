//! `cargo xtask bench --peers`: Pinocchio's RNEA, CRBA and ABA on the same Panda and ring of
//! states as our `plant/chain_*_n7` benches (benches/peers/pinocchio/README.md).
//!
//! 1. A virtual environment under the target directory (`peers-venv`) gets PyPI's `pin` and
//!    `cmeel-eigen` wheels: Pinocchio's Python bindings, its headers, Boost's and Eigen's.
//! 2. `export_model.py` loads the shipped URDF with Pinocchio's Python parser and writes the
//!    model's text serialization (the C++ side then needs no URDF parser).
//! 3. `timer.cpp` is compiled twice (portable and `-march=native`, header-only Pinocchio, Boost's
//!    MPL limits raised as Pinocchio's CMake configuration does), and each build writes its ns
//!    per call to `peers/pinocchio.json` and `peers/pinocchio-native.json`, with its results for
//!    the ring's first state (`check_*`), which the benches then compare with our chain
//!    (`SAC_PINOCCHIO_CHECK`, benches/chain.rs).
//!
//! Nothing here fails the command: what is missing (python3, pip, a compiler) is said in a note
//! and the Pinocchio columns show "not run".

use super::json::{field, number, object_fields, string_value};
use std::path::{Path, PathBuf};
use std::process::{Child, Command};

/// A peer's ns per call on the Panda ring, and how it was built.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct PeerTimes {
    pub(crate) rnea: Option<f64>,
    pub(crate) crba: Option<f64>,
    pub(crate) fd: Option<f64>,
    /// Version, compiler and flags, for the page.
    pub(crate) label: String,
}

/// What `--peers` got: Pinocchio's two builds (either may be missing) and notes on what failed.
#[derive(Debug, Default)]
pub(super) struct PeerRun {
    pub(super) portable: Option<PeerTimes>,
    pub(super) native: Option<PeerTimes>,
    pub(super) notes: Vec<String>,
}

/// The timer's JSON: `pinocchio_{rnea,crba,fd}_n7` (ns per call, the median of its passes).
pub(super) fn parse_pinocchio(json: &str) -> Result<PeerTimes, String> {
    let f = object_fields(json).ok_or("not a JSON object")?;
    let ns = |k: &str| field(&f, k).and_then(number);
    let s = |k: &str| field(&f, k).and_then(string_value).unwrap_or_default();
    let t = PeerTimes {
        rnea: ns("pinocchio_rnea_n7"),
        crba: ns("pinocchio_crba_n7"),
        fd: ns("pinocchio_fd_n7"),
        label: format!(
            "Pinocchio {} (g++ {}, {})",
            s("version"),
            s("compiler"),
            s("flags")
        ),
    };
    if t.rnea.is_none() && t.crba.is_none() && t.fd.is_none() {
        return Err(
            "no `pinocchio_rnea_n7`, `pinocchio_crba_n7` or `pinocchio_fd_n7` number".into(),
        );
    }
    Ok(t)
}

/// The compiler's flags for both builds, and the extra one for the native build.
const CXX_FLAGS: [&str; 8] = [
    "-std=c++17",
    "-O3",
    "-DNDEBUG",
    // As Pinocchio's CMake configuration (pinocchioTargets.cmake) asks of its users.
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
    "-w",
];
const NATIVE_FLAG: &str = "-march=native";

/// Runs Pinocchio's timer in both builds; `target` is the workspace's target directory.
pub(super) fn pinocchio(root: &Path, target: &Path) -> PeerRun {
    let mut run = PeerRun::default();
    match prepare(root, target) {
        Ok((prefix, model)) => {
            let out = target.join("peers");
            let builds = [("portable", false), ("native", true)];
            // Both builds at once: each is minutes of one core (Pinocchio's headers).
            let children: Vec<_> = builds
                .iter()
                .map(|(name, native)| (*name, compile(root, &prefix, &out, name, *native)))
                .collect();
            for ((name, _), (_, child)) in builds.iter().zip(children) {
                let exe = out.join(format!("timer-{name}"));
                let result = child.and_then(|c| wait(c, &format!("compiling timer-{name}")));
                let json = out.join(if *name == "native" {
                    "pinocchio-native.json"
                } else {
                    "pinocchio.json"
                });
                match result.and_then(|()| time(&exe, &model, &json)) {
                    Ok(t) if *name == "native" => run.native = Some(t),
                    Ok(t) => run.portable = Some(t),
                    Err(e) => run.notes.push(format!("Pinocchio ({name} build): {e}")),
                }
            }
        }
        Err(e) => run
            .notes
            .push(format!("Pinocchio: {e}; no Pinocchio column")),
    }
    run
}

/// The venv with the wheels, the cmeel prefix, and the exported model.
fn prepare(root: &Path, target: &Path) -> Result<(PathBuf, PathBuf), String> {
    let venv = target.join("peers-venv");
    let python = venv.join("bin").join("python");
    if !python.exists() {
        let ok = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .map_err(|e| format!("python3 is not available ({e})"))?;
        if !ok.success() {
            return Err(format!(
                "`python3 -m venv {}` failed ({ok}): is python3-venv installed?",
                venv.display()
            ));
        }
    }
    let has_pin = Command::new(&python)
        .args(["-c", "import pinocchio"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_pin {
        let mut pip = Command::new(venv.join("bin").join("pip"));
        pip.args(["install", "--quiet", "pin", "cmeel-eigen"]);
        super::show(&pip);
        let ok = pip
            .status()
            .map_err(|e| format!("pip is not available ({e})"))?;
        if !ok.success() {
            return Err(format!("`pip install pin cmeel-eigen` failed ({ok})"));
        }
    }
    let prefix = cmeel_prefix(&venv)
        .ok_or_else(|| format!("no cmeel.prefix under {}/lib/python3.*", venv.display()))?;
    let out = target.join("peers");
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let model = out.join("panda.txt");
    let mut export = Command::new(&python);
    export
        .arg(root.join("benches/peers/pinocchio/export_model.py"))
        .arg(root.join("crates/sim/robots/panda.urdf"))
        .arg(&model);
    super::show(&export);
    let ok = export
        .status()
        .map_err(|e| format!("cannot run export_model.py: {e}"))?;
    if !ok.success() {
        return Err(format!("export_model.py failed ({ok})"));
    }
    Ok((prefix, model))
}

/// `<venv>/lib/python3.*/site-packages/cmeel.prefix`.
fn cmeel_prefix(venv: &Path) -> Option<PathBuf> {
    std::fs::read_dir(venv.join("lib"))
        .ok()?
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("python3"))
        .map(|e| e.path().join("site-packages").join("cmeel.prefix"))
        .find(|p| p.join("include").join("pinocchio").is_dir())
}

/// Starts compiling `timer-<name>`, or `None` when the binary is newer than its source and was
/// built with the same command (kept in `timer-<name>.cmd`).
fn compile(
    root: &Path,
    prefix: &Path,
    out: &Path,
    name: &str,
    native: bool,
) -> Result<Option<Child>, String> {
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "g++".to_string());
    let src = root.join("benches/peers/pinocchio/timer.cpp");
    let exe = out.join(format!("timer-{name}"));
    let include = prefix.join("include");
    let eigen = if include.join("eigen3").join("Eigen").is_dir() {
        include.join("eigen3")
    } else {
        include.clone()
    };
    let lib = prefix.join("lib");
    let mut flags: Vec<String> = CXX_FLAGS.iter().map(|s| (*s).to_string()).collect();
    if native {
        flags.push(NATIVE_FLAG.to_string());
    }
    let shown: Vec<&str> = flags
        .iter()
        .map(String::as_str)
        .filter(|f| ["-O3", NATIVE_FLAG].contains(f))
        .collect();
    let mut c = Command::new(&cxx);
    c.args(&flags)
        .arg(format!("-DTIMER_FLAGS=\"{}\"", shown.join(" ")))
        .arg(format!("-I{}", include.display()))
        .arg(format!("-I{}", eigen.display()))
        .arg(&src)
        .arg("-o")
        .arg(&exe)
        .arg(format!("-L{}", lib.display()))
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .arg("-lboost_serialization");
    let cmd = format!("{c:?}");
    let stamp = exe.with_extension("cmd");
    let fresh = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if fresh(&exe) > fresh(&src) && std::fs::read_to_string(&stamp).is_ok_and(|s| s == cmd) {
        return Ok(None);
    }
    let _ = std::fs::remove_file(&stamp);
    super::show(&c);
    let child = c
        .spawn()
        .map_err(|e| format!("no C++ compiler (`{cxx}`: {e})"))?;
    std::fs::write(&stamp, &cmd).map_err(|e| format!("cannot write {}: {e}", stamp.display()))?;
    Ok(Some(child))
}

fn wait(child: Option<Child>, what: &str) -> Result<(), String> {
    let Some(mut c) = child else {
        return Ok(());
    };
    let status = c.wait().map_err(|e| format!("{what}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

fn time(exe: &Path, model: &Path, json: &Path) -> Result<PeerTimes, String> {
    let mut c = Command::new(exe);
    c.arg(model).arg(json);
    super::show(&c);
    let status = c
        .status()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    if !status.success() {
        return Err(format!("{} failed ({status})", exe.display()));
    }
    let text = std::fs::read_to_string(json)
        .map_err(|e| format!("cannot read {}: {e}", json.display()))?;
    parse_pinocchio(&text).map_err(|e| format!("{}: {e}", json.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_timers_json_gives_ns_per_call_and_its_build() {
        let json = r#"{"version": "4.1.0", "compiler": "12.2.0", "flags": "-O3 -march=native", "passes": 7, "calls_per_pass": 32768, "pinocchio_rnea_n7": 1767.460, "pinocchio_crba_n7": 600.406, "pinocchio_fd_n7": 4879.087, "pinocchio_rnea_n7_best": 1463.741, "check_crba_m00": 1.39}"#;
        let t = parse_pinocchio(json).unwrap();
        assert_eq!(
            (t.rnea, t.crba, t.fd),
            (Some(1767.46), Some(600.406), Some(4879.087))
        );
        assert_eq!(t.label, "Pinocchio 4.1.0 (g++ 12.2.0, -O3 -march=native)");
        let partial = parse_pinocchio(r#"{"pinocchio_crba_n7": 600}"#).unwrap();
        assert_eq!((partial.rnea, partial.crba), (None, Some(600.0)));
        assert!(parse_pinocchio(r#"{"version": "4.1.0"}"#).is_err());
        assert!(parse_pinocchio("[]").is_err());
    }
}
