//! Output directories that never cost the user a file.
//!
//! A command that writes a directory (`--out DIR`) may only
//!
//! * create a new directory, or
//! * replace an empty directory, or one that this tool wrote before — recognised by the marker
//!   file [`MARKER`] that it writes into every output directory.
//!
//! Anything else at `DIR` — a directory with other files, a regular file, a device, a FIFO, a
//! symbolic link — and any `DIR` that contains one of the run's inputs is refused before anything
//! is touched. The new contents are written into a staging directory `.NAME.partial-PID` beside
//! `DIR` and swapped in only when complete: on Linux with one `renameat2(RENAME_EXCHANGE)`, so at
//! every instant `DIR` holds either the old output or the new one; elsewhere with two renames.
//! A command stopped by a signal it can catch (SIGINT, SIGTERM, SIGHUP) removes its staging
//! itself and leaves `DIR` as it was ([`super::interrupt`]).
//! Staging (`.partial-PID`) and swapped-out (`.old-PID`) siblings left by a killed process (its PID
//! no longer runs) are removed by the next command that writes the same `DIR` — and if the kill
//! fell between the two renames, the old output is put back first.

use std::ffi::OsString;
use std::fmt;
use std::fs;
use std::io;
use std::path::{Component, Path, PathBuf};

use crate::Error;
use crate::source::kind_of;

/// The marker file in every output directory: its presence lets a later run replace the
/// directory whole.
pub const MARKER: &str = ".sac-sim-output";

const MARKER_TEXT: &str = "This directory was written by sac-sim, which may replace it whole.\n\
Files you add here are lost when it does: keep your own files elsewhere.\n";

/// Where results go without `--out`: `target/sim/` of the Cargo workspace that contains the
/// current directory (`$CARGO_TARGET_DIR/sim/` when that is set), or `target/sim/` of the current
/// directory outside any workspace. Found at run time, never compiled in.
pub fn default_root() -> PathBuf {
    if let Some(t) = std::env::var_os("CARGO_TARGET_DIR").filter(|t| !t.is_empty()) {
        return PathBuf::from(t).join("sim");
    }
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    let workspace = cwd.ancestors().find(|d| {
        fs::read_to_string(d.join("Cargo.toml")).is_ok_and(|t| {
            t.lines()
                .any(|l| l.split('#').next().unwrap_or_default().trim() == "[workspace]")
        })
    });
    workspace.unwrap_or(&cwd).join("target").join("sim")
}

/// An output directory that is not ours to replace, or cannot be looked at: what
/// [`OutputDir::claim`] (and [`Staging::commit`], checking again) refuses. Each message starts
/// with `--out DIR: `.
#[derive(Debug)]
#[non_exhaustive]
pub enum OutputDirError {
    /// The path ends in no directory's name of its own (`..`, `/`).
    NoName {
        /// The path as given.
        dir: PathBuf,
    },
    /// A directory with files this tool did not write (no [`MARKER`]).
    Foreign {
        /// The directory.
        dir: PathBuf,
    },
    /// Something else than a directory is at the path.
    InTheWay {
        /// The path.
        dir: PathBuf,
        /// What is there: `regular file`, `symbolic link`, `FIFO`, ….
        kind: &'static str,
    },
    /// The directory is, or holds, one of the files the command reads.
    HoldsInput {
        /// The directory.
        dir: PathBuf,
        /// The input inside it.
        input: PathBuf,
    },
    /// What is at the path cannot be inspected, or the directory cannot be read.
    Unreadable {
        /// The path.
        dir: PathBuf,
        /// `true` when the directory's listing failed (else its metadata).
        listing: bool,
        /// The operating system's error.
        source: io::Error,
    },
    /// Files this tool did not write appeared in the directory while the command ran: they are
    /// back in place and the new output is at `moved_to`.
    Appeared {
        /// The directory.
        dir: PathBuf,
        /// Where the new output is.
        moved_to: PathBuf,
    },
}

impl fmt::Display for OutputDirError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutputDirError::NoName { dir } => write!(
                f,
                "--out {}: names no directory of its own (give a path that ends in a new directory's name)",
                dir.display()
            ),
            OutputDirError::Foreign { dir } => write!(
                f,
                "--out {}: the directory holds files that sac-sim did not write (it has no {MARKER} marker); refusing to replace it — choose a new directory, or remove this one yourself",
                dir.display()
            ),
            OutputDirError::InTheWay { dir, kind } => write!(
                f,
                "--out {}: a {kind} is in the way; refusing to replace it with a directory",
                dir.display()
            ),
            OutputDirError::HoldsInput { dir, input } => write!(
                f,
                "--out {}: it holds {}, a file this command reads; refusing to replace it (choose another --out)",
                dir.display(),
                input.display()
            ),
            OutputDirError::Unreadable {
                dir,
                listing,
                source,
            } => {
                let what = if *listing {
                    "cannot read the directory"
                } else {
                    "cannot inspect it"
                };
                write!(f, "--out {}: {what}: {source}", dir.display())
            }
            OutputDirError::Appeared { dir, moved_to } => write!(
                f,
                "--out {}: files that sac-sim did not write appeared there while it ran; they are back in place and the new output is in {}",
                dir.display(),
                moved_to.display()
            ),
        }
    }
}

impl std::error::Error for OutputDirError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            OutputDirError::Unreadable { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// A directory that may be written: checked by [`OutputDir::claim`], filled through
/// [`OutputDir::stage`].
#[derive(Clone, Debug)]
pub struct OutputDir {
    dir: PathBuf,
    parent: PathBuf,
    name: OsString,
}

/// What is at the output path now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Existing {
    Nothing,
    Replaceable,
}

/// Is process `pid` running?
fn alive(pid: u32) -> bool {
    if pid == std::process::id() {
        // A sibling with our own PID is from an earlier process that had it.
        return false;
    }
    #[cfg(target_os = "linux")]
    {
        Path::new("/proc").join(pid.to_string()).exists()
    }
    #[cfg(not(target_os = "linux"))]
    {
        true
    }
}

/// `true` when `dir` holds the marker (a regular file) or nothing at all.
fn ours_or_empty(dir: &Path) -> io::Result<bool> {
    if fs::symlink_metadata(dir.join(MARKER)).is_ok_and(|m| m.is_file()) {
        return Ok(true);
    }
    Ok(fs::read_dir(dir)?.next().is_none())
}

impl OutputDir {
    /// Checks that `dir` may be written (see the module doc) and that it contains none of
    /// `inputs` (files and directories the command reads), and cleans up what killed runs left
    /// beside it. Nothing of the user's is touched; the error says what is in the way.
    pub fn claim(dir: &Path, inputs: &[&Path]) -> Result<Self, OutputDirError> {
        let name = match dir.components().next_back() {
            Some(Component::Normal(n)) => n.to_os_string(),
            _ => {
                return Err(OutputDirError::NoName {
                    dir: dir.to_path_buf(),
                });
            }
        };
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let out = Self {
            dir: dir.to_path_buf(),
            parent,
            name,
        };
        out.clean_stale();
        out.check_inputs(inputs)?;
        out.existing()?;
        Ok(out)
    }

    /// The output path.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    fn sibling(&self, kind: &str, pid: u32) -> PathBuf {
        let mut n = OsString::from(".");
        n.push(&self.name);
        n.push(format!(".{kind}-{pid}"));
        self.parent.join(n)
    }

    /// What is at the path, or why it must not be touched.
    fn existing(&self) -> Result<Existing, OutputDirError> {
        let dir = || self.dir.clone();
        match fs::symlink_metadata(&self.dir) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(Existing::Nothing),
            Err(source) => Err(OutputDirError::Unreadable {
                dir: dir(),
                listing: false,
                source,
            }),
            Ok(m) if m.file_type().is_dir() => match ours_or_empty(&self.dir) {
                Ok(true) => Ok(Existing::Replaceable),
                Ok(false) => Err(OutputDirError::Foreign { dir: dir() }),
                Err(source) => Err(OutputDirError::Unreadable {
                    dir: dir(),
                    listing: true,
                    source,
                }),
            },
            Ok(m) => Err(OutputDirError::InTheWay {
                dir: dir(),
                kind: kind_of(&m.file_type()),
            }),
        }
    }

    /// Refuses an output directory that is or contains one of `inputs` — the file itself, or a
    /// symbolic link to it that replacing the directory would delete.
    fn check_inputs(&self, inputs: &[&Path]) -> Result<(), OutputDirError> {
        let out = match fs::canonicalize(&self.dir) {
            Ok(p) => p,
            Err(_) => match fs::canonicalize(&self.parent) {
                Ok(p) => p.join(&self.name),
                // The parent does not exist yet: nothing can be inside.
                Err(_) => return Ok(()),
            },
        };
        for input in inputs {
            // Where the input's name is (a link stays a link), and where it leads.
            let named = input.file_name().and_then(|name| {
                let parent = input.parent().filter(|p| !p.as_os_str().is_empty());
                fs::canonicalize(parent.unwrap_or(Path::new(".")))
                    .ok()
                    .map(|p| p.join(name))
            });
            let target = fs::canonicalize(input).ok();
            if named.iter().chain(&target).any(|p| p.starts_with(&out)) {
                return Err(OutputDirError::HoldsInput {
                    dir: self.dir.clone(),
                    input: input.to_path_buf(),
                });
            }
        }
        Ok(())
    }

    /// Removes the staging and swapped-out siblings of processes that no longer run; if the
    /// output itself is missing and a swapped-out copy is there, puts that back first.
    fn clean_stale(&self) {
        let Ok(entries) = fs::read_dir(&self.parent) else {
            return;
        };
        let mut prefix = OsString::from(".");
        prefix.push(&self.name);
        let prefix = prefix.to_string_lossy().into_owned();
        let mut stale: Vec<(String, PathBuf)> = entries
            .filter_map(Result::ok)
            .filter_map(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                let rest = n.strip_prefix(&prefix)?;
                let (kind, pid) = rest.strip_prefix('.')?.split_once('-')?;
                let pid: u32 = pid.parse().ok()?;
                ((kind == "partial" || kind == "old") && !alive(pid))
                    .then(|| (kind.to_string(), e.path()))
            })
            .filter(|(_, p)| fs::symlink_metadata(p).is_ok_and(|m| m.is_dir()))
            .filter(|(_, p)| ours_or_empty(p).unwrap_or(false))
            .collect();
        stale.sort();
        let lost = fs::symlink_metadata(&self.dir).is_err();
        if let Some((_, old)) = stale.iter().find(|(k, _)| k == "old").filter(|_| lost) {
            let _ = fs::rename(old, &self.dir);
        }
        for (_, p) in stale {
            if p.exists() {
                let _ = fs::remove_dir_all(&p);
            }
        }
    }

    /// A fresh staging directory holding the marker, to be filled and then
    /// [`commit`](Staging::commit)ted. Dropped uncommitted, it is removed.
    pub fn stage(&self) -> Result<Staging<'_>, Error> {
        fs::create_dir_all(&self.parent)
            .map_err(|e| Error::io("cannot create", &self.parent, e))?;
        let path = self.sibling("partial", std::process::id());
        if fs::symlink_metadata(&path).is_ok() {
            fs::remove_dir_all(&path).map_err(|e| Error::io("cannot clear", &path, e))?;
        }
        fs::create_dir(&path).map_err(|e| Error::io("cannot create", &path, e))?;
        let staging = Staging {
            out: self,
            path,
            committed: false,
        };
        fs::write(staging.path.join(MARKER), MARKER_TEXT)
            .map_err(|e| Error::io("cannot write into", &staging.path, e))?;
        Ok(staging)
    }
}

/// A staging directory being filled; see [`OutputDir::stage`].
#[derive(Debug)]
pub struct Staging<'a> {
    out: &'a OutputDir,
    path: PathBuf,
    committed: bool,
}

impl Staging<'_> {
    /// Where to write the files.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Puts the staged directory in place of the output, atomically where the OS allows; the
    /// previous output (checked again to be ours) is removed. A signal caught before the swap
    /// stops it from starting ([`super::interrupt`]): the staging is removed, the output left
    /// as it was; once started, the swap finishes.
    pub fn commit(mut self) -> Result<(), Error> {
        let target = &self.out.dir;
        let existing = self.out.existing()?;
        super::interrupt::check()?;
        match existing {
            Existing::Nothing => {
                swap::create(&self.path, target)
                    .map_err(|e| Error::io("cannot create", target, e))?;
            }
            Existing::Replaceable => {
                let old = self.out.sibling("old", std::process::id());
                swap::replace(&self.path, target, &old)
                    .map_err(|e| Error::io("cannot replace", target, e))?;
                // `old` now holds what was at the target. Someone may have put their own files
                // there since the check: then put them back and refuse.
                if !ours_or_empty(&old).unwrap_or(false) {
                    let _ = swap::replace(&old, target, &self.path);
                    let _ = fs::rename(&self.path, &old);
                    return Err(OutputDirError::Appeared {
                        dir: target.clone(),
                        moved_to: old,
                    }
                    .into());
                }
                let _ = fs::remove_dir_all(&old);
            }
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staging<'_> {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.path);
        }
    }
}

/// The two renames of the swap.
mod swap {
    use std::io;
    use std::path::Path;

    /// `staged` becomes `target`, which must not exist.
    pub fn create(staged: &Path, target: &Path) -> io::Result<()> {
        #[cfg(target_os = "linux")]
        {
            use rustix::fs::{CWD, RenameFlags, renameat_with};
            match renameat_with(CWD, staged, CWD, target, RenameFlags::NOREPLACE) {
                Ok(()) => return Ok(()),
                // Not supported by this file system: fall back to a plain rename, which still
                // refuses to replace a non-empty directory or a file.
                Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {}
                Err(e) => return Err(e.into()),
            }
        }
        std::fs::rename(staged, target)
    }

    /// `staged` becomes `target`; what was at `target` ends up at `aside` (so that it can be
    /// checked and removed). One atomic exchange on Linux; two renames elsewhere or where the
    /// file system cannot exchange.
    pub fn replace(staged: &Path, target: &Path, aside: &Path) -> io::Result<()> {
        #[cfg(target_os = "linux")]
        {
            use rustix::fs::{CWD, RenameFlags, renameat_with};
            match renameat_with(CWD, staged, CWD, target, RenameFlags::EXCHANGE) {
                Ok(()) => return std::fs::rename(staged, aside),
                Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {}
                Err(e) => return Err(e.into()),
            }
        }
        std::fs::rename(target, aside)?;
        if let Err(e) = std::fs::rename(staged, target) {
            let _ = std::fs::rename(aside, target);
            return Err(e);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sac-outdir-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn write(out: &OutputDir, file: &str, text: &str) -> Result<(), Error> {
        let s = out.stage()?;
        fs::write(s.path().join(file), text).map_err(|e| Error::io("cannot write", file, e))?;
        s.commit()
    }

    #[test]
    fn a_new_directory_is_created_then_replaced_whole() {
        let b = base("new");
        let dir = b.join("out");
        let out = OutputDir::claim(&dir, &[]).unwrap();
        write(&out, "a.csv", "v1").unwrap();
        assert!(dir.join(MARKER).is_file());
        let out = OutputDir::claim(&dir, &[]).unwrap();
        write(&out, "b.csv", "v2").unwrap();
        assert!(!dir.join("a.csv").exists() && dir.join("b.csv").is_file());
        // Nothing left beside it.
        assert_eq!(fs::read_dir(&b).unwrap().count(), 1);
        fs::remove_dir_all(&b).unwrap();
    }

    #[test]
    fn a_failed_write_removes_its_staging_and_keeps_the_old_output() {
        let b = base("fail");
        let dir = b.join("out");
        write(&OutputDir::claim(&dir, &[]).unwrap(), "a.csv", "v1").unwrap();
        {
            let out = OutputDir::claim(&dir, &[]).unwrap();
            let s = out.stage().unwrap();
            fs::write(s.path().join("a.csv"), "half").unwrap();
            // Dropped without commit: an error path.
        }
        assert_eq!(fs::read_to_string(dir.join("a.csv")).unwrap(), "v1");
        assert_eq!(fs::read_dir(&b).unwrap().count(), 1);
        fs::remove_dir_all(&b).unwrap();
    }

    #[test]
    fn foreign_things_are_refused() {
        let b = base("foreign");
        let notes = b.join("notes");
        fs::create_dir(&notes).unwrap();
        fs::write(notes.join("mine.txt"), "keep").unwrap();
        let e = OutputDir::claim(&notes, &[]).unwrap_err();
        assert!(
            matches!(&e, OutputDirError::Foreign { dir } if *dir == notes),
            "{e:?}"
        );
        assert!(e.to_string().contains("did not write"), "{e}");
        let file = b.join("file");
        fs::write(&file, "keep").unwrap();
        let e = OutputDir::claim(&file, &[]).unwrap_err();
        assert!(
            matches!(
                e,
                OutputDirError::InTheWay {
                    kind: "regular file",
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(
            e.to_string().contains("a regular file is in the way"),
            "{e}"
        );
        std::os::unix::fs::symlink(&notes, b.join("link")).unwrap();
        assert!(
            OutputDir::claim(&b.join("link"), &[])
                .unwrap_err()
                .to_string()
                .contains("symbolic link")
        );
        assert!(OutputDir::claim(Path::new("/dev/null"), &[]).is_err());
        let e = OutputDir::claim(&b, &[&notes.join("mine.txt")]).unwrap_err();
        assert!(matches!(e, OutputDirError::HoldsInput { .. }), "{e:?}");
        assert!(e.to_string().contains("a file this command reads"), "{e}");
        assert!(matches!(
            OutputDir::claim(&b.join(".."), &[]),
            Err(OutputDirError::NoName { .. })
        ));
        assert_eq!(fs::read_to_string(notes.join("mine.txt")).unwrap(), "keep");
        assert_eq!(fs::read_to_string(&file).unwrap(), "keep");
        // An empty directory may be used.
        let empty = b.join("empty");
        fs::create_dir(&empty).unwrap();
        write(&OutputDir::claim(&empty, &[]).unwrap(), "x", "1").unwrap();
        fs::remove_dir_all(&b).unwrap();
    }

    #[test]
    fn stale_siblings_of_dead_processes_are_cleaned_and_a_lost_output_restored() {
        let b = base("stale");
        let dir = b.join("out");
        write(&OutputDir::claim(&dir, &[]).unwrap(), "a.csv", "v1").unwrap();
        // A kill between the two renames of the fallback swap: the output is only at `.old`.
        let dead = u32::MAX - 7;
        let old = b.join(format!(".out.old-{dead}"));
        fs::rename(&dir, &old).unwrap();
        let partial = b.join(format!(".out.partial-{dead}"));
        fs::create_dir(&partial).unwrap();
        fs::write(partial.join(MARKER), MARKER_TEXT).unwrap();
        // A foreign directory with a look-alike name is not touched.
        let foreign = b.join(format!(".out.partial-{}", dead - 1));
        fs::create_dir(&foreign).unwrap();
        fs::write(foreign.join("mine"), "keep").unwrap();
        OutputDir::claim(&dir, &[]).unwrap();
        assert_eq!(fs::read_to_string(dir.join("a.csv")).unwrap(), "v1");
        assert!(!old.exists() && !partial.exists() && foreign.join("mine").exists());
        fs::remove_dir_all(&b).unwrap();
    }
}
