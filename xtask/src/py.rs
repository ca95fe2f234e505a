//! `cargo xtask py [--wheel]`: the Python package (python/) built as a wheel, linted, and tested
//! from that wheel in a virtual environment that has no Rust toolchain.
//!
//! 1. Python 3 with `venv` (Debian's `python3` and `python3-venv`, installed with apt-get when
//!    missing: a fresh machine may have none);
//! 2. the build environment `target/py-venv`, created once, with maturin from the package index;
//! 3. the crate's format and clippy checks (it is its own workspace, outside `--workspace`);
//! 4. `maturin build --release`: one abi3 wheel (CPython 3.9 and later, `pyo3/abi3-py39`) in
//!    `target/wheels/`, built in the workspace's target directory with the workspace's release
//!    profile, so it shares the compiled dependencies of the workspace's own release builds.
//!    `--wheel` stops here and prints the wheel's path: `pip install target/wheels/sac-*.whl`
//!    needs no Rust;
//! 5. a fresh environment `target/py-test-venv` (removed and made anew every run), the wheel
//!    installed into it with its `test` extra, binary packages only, with a `PATH` that has no
//!    `cargo`, `rustc` or `rustup` (nor cargo's `bin/`), so nothing can be compiled there;
//! 6. pytest on python/tests in that environment, against the debug build of `sac-sim` for the
//!    command line's side (the one the test stage built); `test_wheel.py` checks that `sac` came
//!    from the wheel and that no toolchain was on `PATH`.

use std::ffi::OsString;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::{apt_install, cargo_with, has_tool, run, workspace_root};

/// What pip installs into the build environment.
const BUILD_PACKAGES: [&str; 1] = ["maturin>=1.8,<2"];

/// The test environment's floor for the wheel's runtime and its `test` extra.
const TEST_PACKAGES: [&str; 3] = ["numpy>=1.24", "mujoco>=3.1", "pytest>=7"];

/// The programs that must not be on the test environment's `PATH`.
const TOOLCHAIN: [&str; 3] = ["cargo", "rustc", "rustup"];

/// `true` when `python3` can create a virtual environment with pip in it.
fn python_with_venv() -> bool {
    has_tool("python3")
        && Command::new("python3")
            .args(["-c", "import venv, ensurepip"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
}

/// What `cargo xtask py` was asked to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Steps 1-6.
    Test,
    /// Steps 1, 2 and 4.
    Wheel,
}

fn mode(args: &[String]) -> Result<Mode, String> {
    match args {
        [] => Ok(Mode::Test),
        [flag] if flag == "--wheel" => Ok(Mode::Wheel),
        _ => Err(format!(
            "usage: cargo xtask py [--wheel] (got `{}`)",
            args.join(" ")
        )),
    }
}

/// A virtual environment's `python -m pip install --quiet ARGS`.
fn pip(python: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(python);
    c.args([
        "-m",
        "pip",
        "--disable-pip-version-check",
        "install",
        "--quiet",
    ]);
    c.args(args);
    c
}

/// Creates the virtual environment `venv` unless it has a Python already; returns its `bin/`.
fn venv_at(venv: &Path) -> Result<PathBuf, String> {
    let bin = venv.join("bin");
    if !bin.join("python").exists() {
        let mut c = Command::new("python3");
        c.args(["-m", "venv"]).arg(venv);
        run(c)?;
    }
    Ok(bin)
}

/// `cargo xtask py [--wheel]`.
pub fn run_py(args: &[String]) -> Result<(), String> {
    let mode = mode(args)?;
    if !python_with_venv() {
        apt_install("py", "Python 3 with venv", &["python3", "python3-venv"])?;
    }
    let root = workspace_root();
    let target = super::target_dir();
    let venv = target.join("py-venv");
    let bin = venv_at(&venv)?;
    let python = bin.join("python");
    run(pip(&python, &BUILD_PACKAGES))?;
    let manifest = root.join("python").join("Cargo.toml");
    // The workspace's target directory: the extension's release build shares the harness's
    // compiled dependencies with the workspace's release builds, its clippy run those of the
    // workspace's clippy.
    let with_env = |mut c: Command| {
        c.current_dir(&root)
            .env("VIRTUAL_ENV", &venv)
            .env("PATH", path_with(&bin, std::env::var_os("PATH")))
            .env("PYO3_PYTHON", &python)
            .env("CARGO_TARGET_DIR", &target);
        c
    };
    if mode == Mode::Test {
        let mut fmt = cargo_with(&["fmt", "--check", "--manifest-path"]);
        fmt.arg(&manifest);
        run(with_env(fmt))?;
        let mut clippy = cargo_with(&["clippy", "--all-targets", "--manifest-path"]);
        clippy.arg(&manifest).args(["--", "-D", "warnings"]);
        run(with_env(clippy))?;
    }
    let wheel = build_wheel(&target, &manifest, &python, &with_env)?;
    if mode == Mode::Wheel {
        println!("{}", wheel.display());
        eprintln!(
            "xtask py: the wheel is {}; `pip install {}` needs no Rust toolchain",
            wheel.display(),
            wheel.display()
        );
        return Ok(());
    }
    // The command line's debug build (in `ci`, the test stage's).
    let sim = super::sim_debug_binary()?;
    test_wheel(&root, &target, &wheel, &sim)
}

/// Step 4: `maturin build --release` into `target/wheels/`; returns the wheel. Older `sac`
/// wheels there are removed first, so the one left is the one just built.
fn build_wheel(
    target: &Path,
    manifest: &Path,
    python: &Path,
    with_env: &dyn Fn(Command) -> Command,
) -> Result<PathBuf, String> {
    let wheels = target.join("wheels");
    for old in sac_wheels(&wheels) {
        fs::remove_file(&old).map_err(|e| format!("py: cannot remove {}: {e}", old.display()))?;
    }
    super::first_build_notice(
        "release",
        &["--manifest-path".as_ref(), manifest.as_os_str()],
    );
    let maturin = python.with_file_name("maturin");
    let mut c = Command::new(&maturin);
    c.args(["build", "--release", "--manifest-path"])
        .arg(manifest)
        .arg("--interpreter")
        .arg(python)
        .arg("--out")
        .arg(&wheels);
    run(with_env(c))?;
    match sac_wheels(&wheels).as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(format!(
            "py: maturin finished but left no sac-*.whl in {}",
            wheels.display()
        )),
        many => Err(format!(
            "py: maturin left {} sac wheels in {}, expected one",
            many.len(),
            wheels.display()
        )),
    }
}

/// The `sac-*.whl` files in `dir`, sorted.
fn sac_wheels(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("sac-") && n.ends_with(".whl"))
        })
        .collect();
    found.sort();
    found
}

/// Steps 5 and 6: the wheel in a fresh environment without a toolchain, then pytest.
fn test_wheel(root: &Path, target: &Path, wheel: &Path, sim: &Path) -> Result<(), String> {
    let venv = target.join("py-test-venv");
    if venv.exists() {
        fs::remove_dir_all(&venv)
            .map_err(|e| format!("py: cannot remove {}: {e}", venv.display()))?;
    }
    let bin = venv_at(&venv)?;
    let (path, dropped) = toolchain_free_path(std::env::var_os("PATH"), cargo_home_bin());
    if !dropped.is_empty() {
        let shown: Vec<String> = dropped.iter().map(|d| d.display().to_string()).collect();
        eprintln!(
            "xtask py: the test environment's PATH leaves out {} (cargo, rustc or rustup)",
            shown.join(", ")
        );
    }
    let path = path_with(&bin, Some(path));
    let sealed = |mut c: Command| {
        c.current_dir(root)
            .env("VIRTUAL_ENV", &venv)
            .env("PATH", &path)
            .env("SAC_WHEEL", wheel);
        for var in [
            "CARGO",
            "CARGO_HOME",
            "CARGO_TARGET_DIR",
            "RUSTC",
            "RUSTUP_HOME",
            "RUSTUP_TOOLCHAIN",
            "PYO3_PYTHON",
        ] {
            c.env_remove(var);
        }
        c
    };
    let mut with_extra = OsString::from(wheel);
    with_extra.push("[test]");
    let mut install = pip(&bin.join("python"), &["--only-binary", ":all:"]);
    install.arg(with_extra).args(TEST_PACKAGES);
    run(sealed(install)).map_err(|e| {
        format!("{e}\npy: the wheel did not install in an environment without Rust")
    })?;
    let mut pytest = Command::new(bin.join("pytest"));
    pytest
        .args(["-q", "-p", "no:cacheprovider"])
        .arg(root.join("python").join("tests"))
        .env("SAC_SIM", sim);
    run(sealed(pytest))
}

/// cargo's `bin/`: `$CARGO_HOME/bin`, else `~/.cargo/bin`.
fn cargo_home_bin() -> Option<PathBuf> {
    std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".cargo")))
        .map(|h| h.join("bin"))
}

/// `path` without cargo's `bin/` and without any directory holding `cargo`, `rustc` or
/// `rustup`; returns it and the directories left out.
fn toolchain_free_path(
    path: Option<OsString>,
    cargo_bin: Option<PathBuf>,
) -> (OsString, Vec<PathBuf>) {
    let (mut kept, mut dropped) = (Vec::new(), Vec::new());
    for dir in path.iter().flat_map(std::env::split_paths) {
        let toolchain = cargo_bin.as_deref() == Some(dir.as_path())
            || TOOLCHAIN.iter().any(|t| dir.join(t).exists());
        if toolchain {
            if !dropped.contains(&dir) {
                dropped.push(dir);
            }
        } else {
            kept.push(dir);
        }
    }
    (std::env::join_paths(kept).unwrap_or_default(), dropped)
}

/// `path` with `dir` first.
fn path_with(dir: &Path, path: Option<OsString>) -> OsString {
    let mut paths = vec![dir.to_path_buf()];
    if let Some(p) = path {
        paths.extend(std::env::split_paths(&p));
    }
    std::env::join_paths(paths).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_modes() {
        assert_eq!(mode(&[]), Ok(Mode::Test));
        assert_eq!(mode(&["--wheel".to_string()]), Ok(Mode::Wheel));
        assert!(
            mode(&["--release".to_string()])
                .unwrap_err()
                .contains("usage")
        );
    }

    #[test]
    fn leaves_the_toolchain_off_path() {
        let scratch = std::env::temp_dir().join(format!("xtask-py-path-{}", std::process::id()));
        let _ = fs::remove_dir_all(&scratch);
        let (tools, plain, home) = (
            scratch.join("tools"),
            scratch.join("plain"),
            scratch.join("home"),
        );
        for d in [&tools, &plain, &home] {
            fs::create_dir_all(d).unwrap();
        }
        fs::write(tools.join("rustc"), "").unwrap();
        fs::write(plain.join("python3"), "").unwrap();
        let path = std::env::join_paths([&home, &tools, &plain, &tools]).unwrap();
        let (kept, dropped) = toolchain_free_path(Some(path), Some(home.clone()));
        assert_eq!(
            std::env::split_paths(&kept).collect::<Vec<_>>(),
            vec![plain]
        );
        assert_eq!(dropped, vec![home, tools]);
        let _ = fs::remove_dir_all(&scratch);
    }

    #[test]
    fn finds_only_sac_wheels() {
        let dir = std::env::temp_dir().join(format!("xtask-py-wheels-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        for f in [
            "sac-0.1.0-cp39-abi3-manylinux_2_34_x86_64.whl",
            "other-1.0-py3-none-any.whl",
            "sac-0.1.0.tar.gz",
        ] {
            fs::write(dir.join(f), "").unwrap();
        }
        assert_eq!(
            sac_wheels(&dir),
            vec![dir.join("sac-0.1.0-cp39-abi3-manylinux_2_34_x86_64.whl")]
        );
        assert!(sac_wheels(&dir.join("missing")).is_empty());
        let _ = fs::remove_dir_all(&dir);
    }
}
