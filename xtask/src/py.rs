//! `cargo xtask py`: the Python package (python/) built, linted and tested in a virtual
//! environment of its own.
//!
//! 1. Python 3 with `venv` (Debian's `python3` and `python3-venv`, installed with apt-get when
//!    missing: a fresh machine may have none);
//! 2. the virtual environment `target/py-venv`, created once, with maturin, numpy, mujoco and
//!    pytest from the package index;
//! 3. the crate's format and clippy checks (it is its own workspace, outside `--workspace`);
//! 4. the package installed by the README's line, `pip install ./python` (maturin builds the
//!    extension in the workspace's target directory, sharing its compiled dependencies);
//! 5. pytest on python/tests, against the debug build of `sac-sim` for the command line's side.

use std::path::Path;
use std::process::{Command, Stdio};

use super::{apt_install, cargo_with, has_tool, run, workspace_root};

/// What pip installs into the environment (the build tool, the package's runtime, the tests').
const PACKAGES: [&str; 4] = ["maturin>=1.8,<2", "numpy>=1.24", "mujoco>=3.1", "pytest>=7"];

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

/// `cargo xtask py`.
pub fn run_py(args: &[String]) -> Result<(), String> {
    if let Some(a) = args.first() {
        return Err(format!("py: unexpected argument `{a}` (it takes none)"));
    }
    if !python_with_venv() {
        apt_install("py", "Python 3 with venv", &["python3", "python3-venv"])?;
    }
    let root = workspace_root();
    let venv = root.join("target").join("py-venv");
    let bin = venv.join("bin");
    if !bin.join("python").exists() {
        let mut c = Command::new("python3");
        c.args(["-m", "venv"]).arg(&venv);
        run(c)?;
    }
    let python = bin.join("python");
    let pip = |args: &[&str]| {
        let mut c = Command::new(&python);
        c.args([
            "-m",
            "pip",
            "--disable-pip-version-check",
            "install",
            "--quiet",
        ]);
        c.args(args);
        c
    };
    run(pip(&PACKAGES))?;
    let manifest = root.join("python").join("Cargo.toml");
    // The workspace's target directory: the extension's release build shares the harness's
    // compiled dependencies with the C-ABI and bench stages, its clippy run those of the
    // workspace's clippy.
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), std::path::PathBuf::from);
    let with_env = |mut c: Command| {
        c.current_dir(&root)
            .env("VIRTUAL_ENV", &venv)
            .env("PATH", path_with(&bin))
            .env("PYO3_PYTHON", &python)
            .env("CARGO_TARGET_DIR", &target);
        c
    };
    let mut fmt = cargo_with(&["fmt", "--check", "--manifest-path"]);
    fmt.arg(&manifest);
    run(with_env(fmt))?;
    let mut clippy = cargo_with(&["clippy", "--all-targets", "--manifest-path"]);
    clippy.arg(&manifest).args(["--", "-D", "warnings"]);
    run(with_env(clippy))?;
    // The README's install line, with the build tool already in the environment.
    let mut install = pip(&["--no-build-isolation", "--force-reinstall", "--no-deps"]);
    install.arg(root.join("python"));
    run(with_env(install))?;
    run(cargo_with(&[
        "build", "--quiet", "-p", "sac-sim", "--bin", "sac-sim",
    ]))?;
    let mut pytest = Command::new(bin.join("pytest"));
    pytest
        .args(["-q", "-p", "no:cacheprovider"])
        .arg(root.join("python").join("tests"))
        .env("SAC_SIM", root.join("target").join("debug").join("sac-sim"));
    run(with_env(pytest))
}

/// `PATH` with `dir` first.
fn path_with(dir: &Path) -> std::ffi::OsString {
    let mut paths = vec![dir.to_path_buf()];
    if let Some(p) = std::env::var_os("PATH") {
        paths.extend(std::env::split_paths(&p));
    }
    std::env::join_paths(paths).unwrap_or_default()
}
