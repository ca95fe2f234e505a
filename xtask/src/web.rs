//! `cargo xtask web [--port N | --build | --test]`: the browser playground (crates/web), built,
//! served, and tested in headless Chromium.
//!
//! The build (every mode):
//! 1. the `wasm32-unknown-unknown` target (rustup) and `sac-web` built for it, optimised;
//! 2. wasm-bindgen-cli at the version of the `wasm-bindgen` crate in Cargo.lock, installed with
//!    `cargo install` when missing or different (the CLI and the crate must match exactly):
//!    `--locked` first, then without it when a crate of the CLI's own lock file is gone from the
//!    registry;
//! 3. `wasm-bindgen --target web` into `pkg/` and every file of `crates/web/www/` beside it, in a
//!    fresh directory that replaces `target/web/` only once it is complete.
//!
//! Then `cargo xtask web` serves `target/web/` on `http://127.0.0.1:8000/` (`--port N`; 0 takes
//! any free port) until Ctrl-C, and `--build` stops. `--test`, which `cargo xtask ci` runs, lints
//! `sac-web` for the wasm target (clippy, warnings denied), then:
//! 4. Debian's Chromium, Node.js and npm, installed with apt-get when missing;
//! 5. `npm ci` of `crates/web/test/package-lock.json` (playwright-core, which downloads no
//!    browser) in `target/web-test/`, so the source tree stays clean;
//! 6. the native harness on the paper scenario into `target/web-test/native/`: its
//!    `metrics.json` is what the page must show;
//! 7. the server on a free port in a thread, and `crates/web/test/browser.mjs` in headless
//!    Chromium against it (its checks are listed at its top). It leaves `playground.png` and
//!    `browser-timing.json` in `target/web/`.

mod server;

use std::io::ErrorKind;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::{env, fs};

use super::{apt_install, cargo, cargo_with, ensure_target, has_tool, run as run_cmd};
use server::Server;

/// The page's compilation target.
const WASM_TARGET: &str = "wasm32-unknown-unknown";
/// The port `cargo xtask web` serves on unless told otherwise.
const DEFAULT_PORT: u16 = 8000;
/// Debian's Chromium, the browser of the test.
const CHROMIUM: &str = "/usr/bin/chromium";
/// The oldest Node.js that the pinned playwright-core supports.
const MIN_NODE_MAJOR: u32 = 20;

/// What `cargo xtask web` was asked to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Build, then serve on this port until Ctrl-C.
    Serve(u16),
    /// Build only.
    Build,
    /// Build, then the browser test.
    Test,
}

/// Parses `[--port N | --build | --test]`.
fn mode(args: &[String]) -> Result<Mode, String> {
    let usage = "usage: cargo xtask web [--port N | --build | --test]";
    match args {
        [] => Ok(Mode::Serve(DEFAULT_PORT)),
        [flag] if flag == "--build" => Ok(Mode::Build),
        [flag] if flag == "--test" => Ok(Mode::Test),
        [flag, n] if flag == "--port" => n.parse::<u16>().map(Mode::Serve).map_err(|_| {
            format!("web: --port {n}: expected a port number 0-65535 (0 = any free port)")
        }),
        _ => Err(format!("{usage} (got `{}`)", args.join(" "))),
    }
}

/// The directories and files of the build and the test.
struct Paths {
    /// The workspace root.
    root: PathBuf,
    /// The `sac-web` crate.
    krate: PathBuf,
    /// The static page's sources, `crates/web/www/`.
    www: PathBuf,
    /// The browser test's sources, `crates/web/test/`.
    test_src: PathBuf,
    /// The compiled module, `target/wasm32-unknown-unknown/release/sac_web.wasm`.
    wasm: PathBuf,
    /// The built page, `target/web/`.
    web: PathBuf,
    /// The browser test's working directory, `target/web-test/`.
    test_dir: PathBuf,
}

impl Paths {
    /// The paths of this workspace (the target directory is `CARGO_TARGET_DIR` when set).
    fn new() -> Paths {
        let root = super::workspace_root();
        let target = env::var_os("CARGO_TARGET_DIR").map_or_else(
            || root.join("target"),
            |t| root.join(PathBuf::from(t)), // an absolute CARGO_TARGET_DIR replaces root
        );
        let krate = root.join("crates").join("web");
        Paths {
            www: krate.join("www"),
            test_src: krate.join("test"),
            wasm: target
                .join(WASM_TARGET)
                .join("release")
                .join("sac_web.wasm"),
            web: target.join("web"),
            test_dir: target.join("web-test"),
            krate,
            root,
        }
    }
}

/// The entry point of `cargo xtask web`.
pub fn run(args: &[String]) -> Result<(), String> {
    let mode = mode(args)?;
    let paths = Paths::new();
    build(&paths)?;
    match mode {
        Mode::Build => {
            eprintln!("xtask web: the page is in {}", paths.web.display());
            Ok(())
        }
        Mode::Test => test(&paths),
        Mode::Serve(port) => {
            let server = Server::start(paths.web.clone(), port, true)?;
            println!("sac playground: {}", server.url());
            eprintln!("xtask web: serving {} (Ctrl-C stops)", paths.web.display());
            server.wait()
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The build

/// Steps 1-3: `target/web/` with the wasm-bindgen output in `pkg/` and the static page.
fn build(p: &Paths) -> Result<(), String> {
    compile(p)?;
    package(p)
}

/// Step 1: `sac-web` compiled to `sac_web.wasm`.
fn compile(p: &Paths) -> Result<(), String> {
    if !p.krate.join("Cargo.toml").is_file() {
        return Err(format!(
            "web: {} does not exist: the sac-web crate is not in this checkout",
            p.krate.join("Cargo.toml").display()
        ));
    }
    ensure_target(WASM_TARGET)?;
    super::first_build_notice(
        &format!("{WASM_TARGET}/release"),
        &[
            "-p".as_ref(),
            "sac-web".as_ref(),
            "--target".as_ref(),
            WASM_TARGET.as_ref(),
        ],
    );
    let mut c = cargo_with(&[
        "build",
        "-p",
        "sac-web",
        "--release",
        "--target",
        WASM_TARGET,
    ]);
    c.current_dir(&p.root);
    run_cmd(c).map_err(|e| {
        format!("{e}\nweb: sac-web did not build for {WASM_TARGET} (cargo's messages are above)")
    })?;
    if p.wasm.is_file() {
        Ok(())
    } else {
        Err(format!(
            "web: cargo built sac-web but {} is missing (is it a cdylib named sac_web?)",
            p.wasm.display()
        ))
    }
}

/// Steps 2-3: the matching wasm-bindgen CLI, its output and the static page staged in a fresh
/// directory that then replaces `target/web/`.
fn package(p: &Paths) -> Result<(), String> {
    let lock = p.root.join("Cargo.lock");
    let text = fs::read_to_string(&lock)
        .map_err(|e| format!("web: cannot read {}: {e}", lock.display()))?;
    let version = locked_version(&text, "wasm-bindgen")
        .map_err(|e| format!("web: {}: {e}", lock.display()))?;
    let bindgen = ensure_wasm_bindgen(&version)?;
    if !p.www.join("index.html").is_file() {
        return Err(format!(
            "web: {} is missing",
            p.www.join("index.html").display()
        ));
    }
    let parent = p
        .web
        .parent()
        .ok_or("web: the page's directory has no parent")?;
    let fresh = parent.join("web.new");
    remove_dir(&fresh)?;
    let staged = stage(p, &bindgen, &fresh);
    if let Err(e) = staged {
        // Never leave a half-built page behind; the previous `target/web/` is untouched.
        let _ = fs::remove_dir_all(&fresh);
        return Err(e);
    }
    replace_dir(&fresh, &p.web)
}

/// Fills `dir` (new): wasm-bindgen's output in `pkg/`, then the static page; returns nothing but
/// errors naming the file that failed.
fn stage(p: &Paths, bindgen: &Path, dir: &Path) -> Result<(), String> {
    fs::create_dir_all(dir).map_err(|e| format!("web: cannot create {}: {e}", dir.display()))?;
    let mut c = Command::new(bindgen);
    c.args(["--target", "web", "--no-typescript", "--out-dir"])
        .arg(dir.join("pkg"))
        .arg(&p.wasm);
    run_cmd(c)?;
    let files = copy_tree(&p.www, dir)?;
    eprintln!(
        "xtask web: pkg/ and {files} file(s) of {} staged",
        p.www.display()
    );
    Ok(())
}

/// Replaces `to` by `from` with renames (the old copy goes to `to.old` first, then away).
fn replace_dir(from: &Path, to: &Path) -> Result<(), String> {
    let old = to.with_extension("old");
    remove_dir(&old)?;
    if to.exists() {
        fs::rename(to, &old)
            .map_err(|e| format!("web: cannot move {} aside: {e}", to.display()))?;
    }
    fs::rename(from, to).map_err(|e| {
        format!(
            "web: cannot rename {} to {}: {e}",
            from.display(),
            to.display()
        )
    })?;
    remove_dir(&old)
}

/// Removes `dir` and everything in it; a missing `dir` is fine.
fn remove_dir(dir: &Path) -> Result<(), String> {
    match fs::remove_dir_all(dir) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("web: cannot remove {}: {e}", dir.display())),
    }
}

/// Copies every file under `from` into `to` (made as needed), replacing old copies; returns the
/// number of files copied.
fn copy_tree(from: &Path, to: &Path) -> Result<usize, String> {
    fs::create_dir_all(to).map_err(|e| format!("web: cannot create {}: {e}", to.display()))?;
    let entries =
        fs::read_dir(from).map_err(|e| format!("web: cannot list {}: {e}", from.display()))?;
    let mut files = 0;
    for entry in entries {
        let entry = entry.map_err(|e| format!("web: cannot list {}: {e}", from.display()))?;
        let src = entry.path();
        let dst = to.join(entry.file_name());
        let meta =
            fs::metadata(&src).map_err(|e| format!("web: cannot read {}: {e}", src.display()))?;
        if meta.is_dir() {
            files += copy_tree(&src, &dst)?;
        } else {
            fs::copy(&src, &dst).map_err(|e| {
                format!(
                    "web: cannot copy {} to {}: {e}",
                    src.display(),
                    dst.display()
                )
            })?;
            files += 1;
        }
    }
    Ok(files)
}

/// The version of package `name` in the text of a Cargo.lock; an error when it is absent or
/// locked at more than one version.
fn locked_version(lock: &str, name: &str) -> Result<String, String> {
    let mut versions: Vec<String> = Vec::new();
    for block in lock.split("[[package]]").skip(1) {
        let (mut n, mut v) = (None, None);
        for line in block.lines().map(str::trim) {
            if line.starts_with('[') && !line.starts_with("[[") {
                break; // a table after the packages, such as [metadata]
            }
            if let Some(rest) = line.strip_prefix("name = ") {
                n = Some(rest.trim_matches('"'));
            } else if let Some(rest) = line.strip_prefix("version = ") {
                v = Some(rest.trim_matches('"'));
            }
        }
        match (n, v) {
            (Some(n), Some(v)) if n == name && !versions.iter().any(|x| x == v) => {
                versions.push(v.to_string());
            }
            _ => {}
        }
    }
    match versions.as_slice() {
        [v] => Ok(v.clone()),
        [] => Err(format!("no `{name}` package (does sac-web depend on it?)")),
        many => Err(format!(
            "`{name}` is locked at several versions ({}): the CLI can match only one",
            many.join(", ")
        )),
    }
}

/// The version `exe --version` reports (`wasm-bindgen 0.2.X`), if it runs.
fn bindgen_version(exe: &Path) -> Option<String> {
    let out = Command::new(exe)
        .arg("--version")
        .stderr(Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let rest = text.trim().strip_prefix("wasm-bindgen ")?;
    rest.split_whitespace().next().map(str::to_string)
}

/// Where `cargo install` puts binaries: `$CARGO_INSTALL_ROOT/bin`, `$CARGO_HOME/bin` or
/// `~/.cargo/bin`.
fn cargo_bin() -> PathBuf {
    env::var_os("CARGO_INSTALL_ROOT")
        .or_else(|| env::var_os("CARGO_HOME"))
        .map(PathBuf::from)
        .or_else(|| env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")))
        .unwrap_or_else(|| PathBuf::from(".cargo"))
        .join("bin")
}

/// The wasm-bindgen CLI at `version`, installed first when neither the one on PATH nor cargo's
/// reports it.
fn ensure_wasm_bindgen(version: &str) -> Result<PathBuf, String> {
    let installed = cargo_bin().join("wasm-bindgen");
    let candidates = [PathBuf::from("wasm-bindgen"), installed.clone()];
    let mut found = Vec::new();
    for exe in &candidates {
        match bindgen_version(exe) {
            Some(v) if v == version => return Ok(exe.clone()),
            Some(v) => found.push(format!("{} is {v}", exe.display())),
            None => {}
        }
    }
    eprintln!(
        "xtask web: wasm-bindgen {version} (Cargo.lock's wasm-bindgen) is not installed{}; installing wasm-bindgen-cli {version}",
        if found.is_empty() {
            String::new()
        } else {
            format!(" ({})", found.join(", "))
        }
    );
    let install = |locked: bool| {
        let mut c = cargo();
        c.args(["install", "wasm-bindgen-cli", "--version"])
            .arg(format!("={version}"));
        if locked {
            c.arg("--locked");
        }
        run_cmd(c)
    };
    if let Err(e) = install(true) {
        // A crate in the CLI's own lock file may have been yanked since it was released.
        eprintln!("xtask web: {e}; trying again without --locked");
        install(false)
            .map_err(|e| format!("web: could not install wasm-bindgen-cli {version}: {e}"))?;
    }
    match bindgen_version(&installed) {
        Some(v) if v == version => Ok(installed),
        other => Err(format!(
            "web: installed wasm-bindgen-cli {version}, but {} reports {}",
            installed.display(),
            other.map_or_else(|| "nothing".to_string(), |v| format!("version {v}"))
        )),
    }
}

// ---------------------------------------------------------------------------------------------
// The browser test

/// Steps 4-7, on a built page, after clippy on the crate as the browser compiles it (the
/// workspace's clippy sees only its host build, not the code behind `cfg(not(unix))`).
fn test(p: &Paths) -> Result<(), String> {
    let mut clippy = cargo_with(&[
        "clippy",
        "-p",
        "sac-web",
        "--target",
        WASM_TARGET,
        "--",
        "-D",
        "warnings",
    ]);
    clippy.current_dir(&p.root);
    run_cmd(clippy)?;
    browser_tools(p)?;
    let metrics = native_metrics(p)?;
    browser_test(p, &metrics)
}

/// Steps 4-5: Chromium, Node.js and npm, and the test's `node_modules`.
fn browser_tools(p: &Paths) -> Result<(), String> {
    if !Path::new(CHROMIUM).is_file() {
        apt_install("web", "Chromium", &["chromium"])?;
        if !Path::new(CHROMIUM).is_file() {
            return Err(format!(
                "web: apt-get installed chromium but {CHROMIUM} is missing"
            ));
        }
    }
    if !has_tool("node") || !has_tool("npm") {
        apt_install("web", "Node.js and npm", &["nodejs", "npm"])?;
    }
    check_node()?;
    npm_ci(p)
}

/// Step 7: the server on a free port and `browser.mjs` against it, with `metrics` (the native
/// `metrics.json`) as the reference.
fn browser_test(p: &Paths, metrics: &Path) -> Result<(), String> {
    let script = p.test_dir.join("browser.mjs");
    copy_file(&p.test_src.join("browser.mjs"), &script)?;
    let server = Server::start(p.web.clone(), 0, false)?;
    let mut node = Command::new("node");
    node.arg(&script)
        .current_dir(&p.test_dir)
        .env("SAC_URL", server.url())
        .env("SAC_NATIVE_METRICS", metrics)
        .env("SAC_OUT", &p.web)
        .env("SAC_CHROMIUM", CHROMIUM);
    let result = run_cmd(node).map_err(|e| {
        format!(
            "web: the browser test failed (its report is above): {e}\n\
             (the script is {}; `cargo xtask web` serves the page to look at)",
            p.test_src.join("browser.mjs").display()
        )
    });
    drop(server);
    result
}

/// An error unless `node --version` is at least [`MIN_NODE_MAJOR`].
fn check_node() -> Result<(), String> {
    let out = Command::new("node")
        .arg("--version")
        .output()
        .map_err(|e| format!("web: cannot run node: {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let major = text
        .trim_start_matches('v')
        .split('.')
        .next()
        .and_then(|m| m.parse::<u32>().ok());
    match major {
        Some(m) if m >= MIN_NODE_MAJOR => Ok(()),
        _ => Err(format!(
            "web: Node.js {text} is too old or unknown: the pinned playwright-core needs Node.js {MIN_NODE_MAJOR} or newer"
        )),
    }
}

/// Copies `from` to `to`, naming both on failure.
fn copy_file(from: &Path, to: &Path) -> Result<(), String> {
    fs::copy(from, to).map(|_| ()).map_err(|e| {
        format!(
            "web: cannot copy {} to {}: {e}",
            from.display(),
            to.display()
        )
    })
}

/// Step 5: `target/web-test/` with the test's package.json, package-lock.json and their
/// `node_modules`; `npm ci` runs when the lock file changed or the modules are missing.
fn npm_ci(p: &Paths) -> Result<(), String> {
    fs::create_dir_all(&p.test_dir)
        .map_err(|e| format!("web: cannot create {}: {e}", p.test_dir.display()))?;
    let mut changed = false;
    for name in ["package.json", "package-lock.json"] {
        let src = p.test_src.join(name);
        let dst = p.test_dir.join(name);
        let text =
            fs::read(&src).map_err(|e| format!("web: cannot read {}: {e}", src.display()))?;
        if fs::read(&dst).ok().as_deref() != Some(text.as_slice()) {
            copy_file(&src, &dst)?;
            changed = true;
        }
    }
    let installed = p
        .test_dir
        .join("node_modules")
        .join("playwright-core")
        .join("package.json")
        .is_file();
    if installed && !changed {
        return Ok(());
    }
    let mut c = Command::new("npm");
    c.args(["ci", "--no-audit", "--no-fund"])
        .current_dir(&p.test_dir)
        .env("PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD", "1");
    run_cmd(c).map_err(|e| {
        // A failed install must not look current next time.
        let _ = fs::remove_file(p.test_dir.join("package-lock.json"));
        format!("web: npm ci of {} failed: {e}", p.test_src.display())
    })
}

/// Step 6: the native harness on the paper scenario; returns its `metrics.json`.
fn native_metrics(p: &Paths) -> Result<PathBuf, String> {
    let out = p.test_dir.join("native");
    let scenario = p
        .root
        .join("crates")
        .join("sim")
        .join("scenarios")
        .join("paper.toml");
    // The debug build the cluster and Python steps run too (one build of the harness).
    let mut c = Command::new(super::sim_debug_binary()?);
    c.arg("--scenario")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .current_dir(&p.root);
    run_cmd(c)?;
    let metrics = out.join("metrics.json");
    if metrics.is_file() {
        Ok(metrics)
    } else {
        Err(format!(
            "web: sac-sim ran but wrote no {}",
            metrics.display()
        ))
    }
}

/// A fresh directory for a test under the system's temporary directory, holding a minimal staged
/// page (`index.html`, `pkg/sac_web_bg.wasm`, a scenario), for this module's tests and the
/// server's.
#[cfg(test)]
mod scratch_dir {
    use std::path::PathBuf;
    use std::{env, fs};

    pub(super) fn scratch(name: &str) -> PathBuf {
        let dir = env::temp_dir().join(format!("xtask-web-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("pkg")).unwrap();
        fs::write(dir.join("index.html"), "<!doctype html><p>hi</p>").unwrap();
        fs::write(dir.join("pkg").join("sac_web_bg.wasm"), b"\0asm\x01\0\0\0").unwrap();
        fs::write(dir.join("paper.toml"), "[sim]\ndt = 0.001\n").unwrap();
        dir
    }
}
#[cfg(test)]
use scratch_dir::scratch;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_modes() {
        let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(mode(&[]), Ok(Mode::Serve(8000)));
        assert_eq!(mode(&args(&["--port", "0"])), Ok(Mode::Serve(0)));
        assert_eq!(mode(&args(&["--build"])), Ok(Mode::Build));
        assert_eq!(mode(&args(&["--test"])), Ok(Mode::Test));
        assert!(mode(&args(&["--port", "x"])).is_err());
        assert!(mode(&args(&["--test", "--build"])).is_err());
    }

    #[test]
    fn reads_the_locked_version() {
        let lock = "version = 4\n\n[[package]]\nname = \"wasm-bindgen\"\nversion = \"0.2.130\"\n\
                    dependencies = [\n \"wasm-bindgen-shared\",\n]\n\n[[package]]\n\
                    name = \"wasm-bindgen-shared\"\nversion = \"0.2.131\"\n";
        assert_eq!(locked_version(lock, "wasm-bindgen"), Ok("0.2.130".into()));
        assert!(locked_version(lock, "js-sys").is_err());
        let two = format!("{lock}\n[[package]]\nname = \"wasm-bindgen\"\nversion = \"0.2.99\"\n");
        assert!(
            locked_version(&two, "wasm-bindgen")
                .unwrap_err()
                .contains("0.2.99")
        );
    }

    #[test]
    fn copies_trees_and_replaces_directories() {
        let src = scratch("copy-src");
        let parent = env::temp_dir().join(format!("xtask-web-copy-{}", std::process::id()));
        let _ = fs::remove_dir_all(&parent);
        let (fresh, web) = (parent.join("web.new"), parent.join("web"));
        assert_eq!(copy_tree(&src, &fresh), Ok(3));
        fs::create_dir_all(&web).unwrap();
        fs::write(web.join("stale.js"), "old").unwrap();
        replace_dir(&fresh, &web).unwrap();
        assert!(web.join("pkg").join("sac_web_bg.wasm").is_file());
        assert!(!web.join("stale.js").exists() && !fresh.exists());
        assert!(!parent.join("web.old").exists());
        let _ = fs::remove_dir_all(&parent);
        let _ = fs::remove_dir_all(&src);
    }
}
