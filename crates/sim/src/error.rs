//! What can go wrong in the harness: [`Error`], one variant per kind, so that a library user
//! (the Python package, the playground, code embedding the harness) can match on it. Its
//! [`Display`](fmt::Display) is the one paragraph the command line prints after `error: `.
//!
//! A scenario or robot file keeps its own [`ScenarioError`] (file, line, key); an output
//! directory that must not be replaced its own
//! [`OutputDirError`](crate::output::dir::OutputDirError). Both convert into [`Error`] with `?`.

use std::fmt;
use std::io;
use std::path::PathBuf;

use crate::source::ScenarioError;

/// The result of the harness's fallible functions.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// An error of the harness. The messages (its `Display`) name what is wrong and where; an inner
/// error (an I/O error, a CSV or JSON encoder's) is also its [`source`](std::error::Error::source).
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// A scenario, or a robot file it names, that cannot be read, parsed or validated.
    Scenario(ScenarioError),
    /// Reading, creating or writing the file or directory `path` failed: `{action} {path}:
    /// {source}` (`cannot write runs.csv: …`).
    Io {
        /// What was being done, in words: `cannot write`, `cannot create`, `cannot read shard
        /// file`, ….
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// A CSV log, a JSON file or a shard file could not be encoded or written: `cannot write
    /// {file}: {source}`.
    Write {
        /// The file as the message names it (a path, `runs.csv`, `the shard file`).
        file: String,
        /// The encoder's (or the writer's) error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A figure could not be drawn: `drawing failed: {0}` (the backend's error in words).
    Draw(String),
    /// The work stopped because a signal was caught
    /// ([`crate::output::interrupt`]); the command line prints the signal's own line instead.
    Interrupted,
    /// A signal handler could not be installed: `cannot catch {signal}: {source}`.
    Signal {
        /// The signal's name (`SIGINT`).
        signal: &'static str,
        /// The operating system's error.
        source: io::Error,
    },
    /// The worker threads of a campaign or a tuning could not be started.
    Threads {
        /// The threads asked for.
        jobs: usize,
        /// Why they could not start.
        message: String,
    },
    /// An arm model that cannot be built or put at its start: invalid parameters (a payload, a
    /// drawn mass), or a path's start the inverse kinematics cannot reach.
    Plant(String),
    /// A run that cannot start or go on: the message names the controller or the run seed and
    /// what is wrong (the start out of reach, an invalid board stage, a drawn plant).
    Run(String),
    /// A campaign's shard (`--shard K/N`), a shard file or a set of shards that cannot be read
    /// or merged; the message names the file and what is wrong.
    Campaign(String),
    /// A tuning that cannot run or report: a scenario with several controllers and none
    /// chosen, a search that stopped, every candidate failed.
    Tune(String),
    /// A scenario's text that cannot be edited (not TOML, a missing table).
    Edit(String),
    /// An output directory that is not ours to replace
    /// ([`crate::output::dir::OutputDir::claim`]).
    #[cfg(feature = "host")]
    OutputDir(crate::output::dir::OutputDirError),
    /// Command-line arguments that do not fit the scenario (`--controller` of a controller it
    /// does not configure, …).
    Usage(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Scenario(e) => e.fmt(f),
            Error::Io {
                action,
                path,
                source,
            } => write!(f, "{action} {}: {source}", path.display()),
            Error::Write { file, source } => write!(f, "cannot write {file}: {source}"),
            Error::Draw(why) => write!(f, "drawing failed: {why}"),
            Error::Interrupted => f.write_str("interrupted"),
            Error::Signal { signal, source } => write!(f, "cannot catch {signal}: {source}"),
            Error::Threads { jobs, message } => {
                write!(f, "cannot start {jobs} worker threads: {message}")
            }
            Error::Plant(m)
            | Error::Run(m)
            | Error::Campaign(m)
            | Error::Tune(m)
            | Error::Edit(m)
            | Error::Usage(m) => f.write_str(m),
            #[cfg(feature = "host")]
            Error::OutputDir(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Scenario(e) => Some(e),
            Error::Io { source, .. } | Error::Signal { source, .. } => Some(source),
            Error::Write { source, .. } => Some(source.as_ref()),
            #[cfg(feature = "host")]
            Error::OutputDir(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ScenarioError> for Error {
    fn from(e: ScenarioError) -> Self {
        Error::Scenario(e)
    }
}

#[cfg(feature = "host")]
impl From<crate::output::dir::OutputDirError> for Error {
    fn from(e: crate::output::dir::OutputDirError) -> Self {
        Error::OutputDir(e)
    }
}

impl Error {
    /// [`Error::Io`] of `action` on `path`.
    pub fn io(action: &'static str, path: impl Into<PathBuf>, source: io::Error) -> Self {
        Error::Io {
            action,
            path: path.into(),
            source,
        }
    }

    /// [`Error::Write`] of `file`.
    pub fn write(
        file: impl Into<String>,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Error::Write {
            file: file.into(),
            source: source.into(),
        }
    }

    /// The same error with `context: ` before its message, as a [`Error::Run`] (a plant's or a
    /// board stage's error, named by the controller or run seed that met it); an interruption
    /// stays one.
    pub fn in_run(self, context: impl fmt::Display) -> Self {
        match self {
            Error::Interrupted => Error::Interrupted,
            e => Error::Run(format!("{context}: {e}")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_file_and_the_inner_error_is_the_source() {
        let e = Error::io(
            "cannot write",
            "out/runs.csv",
            io::Error::other("disk full"),
        );
        assert_eq!(e.to_string(), "cannot write out/runs.csv: disk full");
        let source = std::error::Error::source(&e).map(ToString::to_string);
        assert_eq!(source.as_deref(), Some("disk full"));
        assert_eq!(Error::Interrupted.to_string(), "interrupted");
        assert!(std::error::Error::source(&Error::Tune("x".into())).is_none());
        let run = Error::Plant("out of reach".into()).in_run("dsac");
        assert!(
            matches!(&run, Error::Run(m) if m == "dsac: out of reach"),
            "{run:?}"
        );
        assert!(matches!(
            Error::Interrupted.in_run("dsac"),
            Error::Interrupted
        ));
    }
}
