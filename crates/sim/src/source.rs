//! Scenario text and its errors: reading a file safely, locating a key's line, and arrays that
//! must have exactly their length.

use std::fmt;
use std::io::Read as _;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, IgnoredAny, SeqAccess, Visitor};

use crate::limits::MAX_SCENARIO_BYTES;

/// A scenario that could not be read, parsed or validated. The message names the file, the
/// key and (where the key is in the file) the line.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The scenario's name (its path, or `paper.toml` for the built-in one).
    pub file: String,
    /// The 1-based line of the offending key, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "scenario {}, line {l}: {}", self.file, self.message),
            None => write!(f, "scenario {}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// A scenario's name and text: what errors are located in.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Source {
    /// The name in messages (the path as given, or `paper.toml`).
    pub file: String,
    /// The TOML text.
    pub text: String,
}

impl Source {
    /// Reads `path`: a regular file (or a link to one) of at most
    /// [`MAX_SCENARIO_BYTES`], in UTF-8. A directory, device, FIFO or socket is refused before it
    /// is opened, so reading never blocks or runs without end.
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        let fail = |message: String| ScenarioError {
            file: file.clone(),
            line: None,
            message,
        };
        let meta =
            std::fs::metadata(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if !meta.is_file() {
            return Err(fail(format!(
                "not a regular file (a {}); a scenario must be a TOML file",
                kind_of(&meta.file_type())
            )));
        }
        if meta.len() > MAX_SCENARIO_BYTES {
            return Err(fail(format!(
                "the file is {} bytes, more than the {MAX_SCENARIO_BYTES} a scenario may have",
                meta.len()
            )));
        }
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SCENARIO_BYTES + 1).read_to_end(&mut bytes))
            .map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if bytes.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(fail(format!(
                "the file grew past the {MAX_SCENARIO_BYTES} bytes a scenario may have while it was read"
            )));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            fail(format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        Ok(Self { file, text })
    }

    /// An error at `[section] key`, on the key's line when the key is written in the file.
    pub fn error(&self, section: &str, key: &str, message: impl fmt::Display) -> ScenarioError {
        ScenarioError {
            file: self.file.clone(),
            line: locate(&self.text, section, key),
            message: format!("[{section}] {key}: {message}"),
        }
    }

    /// The error of a TOML parse or schema failure, with its line and the key on that line.
    pub fn parse_error(&self, e: &toml::de::Error) -> ScenarioError {
        let line = e.span().map(|s| line_of(&self.text, s.start));
        let message = e.message().trim();
        let message = match line.and_then(|l| key_at(&self.text, l)) {
            Some(key) if !message.contains(&key) => format!("{key}: {message}"),
            _ => message.to_string(),
        };
        ScenarioError {
            file: self.file.clone(),
            line,
            message,
        }
    }
}

/// How a file a scenario names (a URDF robot) is read: [`Source::read`] on the desktop.
pub type ReadFile<'a> = &'a dyn Fn(&Path) -> Result<Source, ScenarioError>;

/// What a file type is, in words.
pub fn kind_of(t: &std::fs::FileType) -> &'static str {
    if t.is_dir() {
        "directory"
    } else if t.is_symlink() {
        "symbolic link"
    } else if let Some(kind) = unix_kind(t) {
        kind
    } else if t.is_file() {
        "regular file"
    } else {
        "special file"
    }
}

/// The kinds only Unix has: FIFOs, sockets, devices.
#[cfg(unix)]
fn unix_kind(t: &std::fs::FileType) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt as _;
    if t.is_fifo() {
        Some("FIFO")
    } else if t.is_socket() {
        Some("socket")
    } else if t.is_block_device() || t.is_char_device() {
        Some("device")
    } else {
        None
    }
}

/// Elsewhere (the browser has no files) there are none.
#[cfg(not(unix))]
fn unix_kind(_: &std::fs::FileType) -> Option<&'static str> {
    None
}

/// The 1-based line of byte offset `offset`.
pub fn line_of(source: &str, offset: usize) -> usize {
    source.get(..offset).map_or(0, |s| s.matches('\n').count()) + 1
}

/// `[section] key` for a `key = value` on 1-based line `line`.
fn key_at(source: &str, line: usize) -> Option<String> {
    let text = source.lines().nth(line.checked_sub(1)?)?;
    let (key, _) = text.split_once('=')?;
    let section = source
        .lines()
        .take(line)
        .filter_map(|l| {
            l.split('#')
                .next()?
                .trim()
                .strip_prefix('[')?
                .strip_suffix(']')
                .map(str::to_string)
        })
        .last();
    let key = key.trim();
    Some(match section {
        Some(s) => format!("[{}] {key}", s.trim()),
        None => key.to_string(),
    })
}

/// The line on which `key` is set inside `[section]`, if it is written there.
pub fn locate(source: &str, section: &str, key: &str) -> Option<usize> {
    let mut in_section = false;
    for (i, line) in source.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            let header = l.split('#').next().unwrap_or_default().trim();
            in_section = header.trim_start_matches('[').trim_end_matches(']').trim() == section;
            continue;
        }
        if in_section && l.split('=').next().is_some_and(|k| k.trim() == key) && l.contains('=') {
            return Some(i + 1);
        }
    }
    None
}

/// An array of exactly `N` numbers in a scenario file: a shorter or longer array is an error
/// that says how many are expected (serde's own arrays ignore extra elements).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed<const N: usize>(pub [f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Fixed<N> {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Exact<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for Exact<N> {
            type Value = Fixed<N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of {N} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut values = [0.0; N];
                for (i, v) in values.iter_mut().enumerate() {
                    *v = seq.next_element()?.ok_or_else(|| {
                        de::Error::custom(format!(
                            "expected an array of {N} numbers, found {i} element(s)"
                        ))
                    })?;
                }
                let mut extra = 0_usize;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    extra += 1;
                }
                if extra > 0 {
                    return Err(de::Error::custom(format!(
                        "expected an array of {N} numbers, found {} elements",
                        N + extra
                    )));
                }
                Ok(Fixed(values))
            }
        }
        d.deserialize_seq(Exact::<N>)
    }
}

impl<const N: usize> From<Fixed<N>> for [f64; N] {
    fn from(f: Fixed<N>) -> Self {
        f.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_finds_keys_in_their_section() {
        let src = "[a]\nx = 1\n[b] # comment\ny = 2\nx = 3\n";
        assert_eq!(locate(src, "a", "x"), Some(2));
        assert_eq!(locate(src, "b", "x"), Some(5));
        assert_eq!(locate(src, "b", "z"), None);
        assert_eq!(line_of(src, 0), 1);
        assert_eq!(line_of(src, 4), 2);
    }

    #[derive(Debug, Deserialize)]
    struct Two {
        #[allow(dead_code)]
        v: Fixed<2>,
    }

    #[test]
    fn fixed_arrays_take_exactly_their_length() {
        let ok: Two = toml::from_str("v = [1.0, 2.5]").unwrap();
        assert_eq!(ok.v, Fixed([1.0, 2.5]));
        for (text, found) in [
            ("v = [1.0, 2.0, 3.0]", "found 3 elements"),
            ("v = [1.0, 2.0, \"junk\"]", "found 3 elements"),
            ("v = [1.0]", "found 1 element"),
        ] {
            let e = toml::from_str::<Two>(text).unwrap_err().to_string();
            assert!(
                e.contains("expected an array of 2 numbers") && e.contains(found),
                "{e}"
            );
        }
        assert!(toml::from_str::<Two>("v = [1.0, \"a\"]").is_err());
    }
}

/// An array of at most `CAP` numbers in a scenario file whose length depends on the robot (a
/// gain array of 2P channels, a `q0` of N joints): kept inline (`Copy`); a longer array is an
/// error that says the most allowed, and the exact length is checked where the robot is known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Upto<const CAP: usize> {
    len: usize,
    values: [f64; CAP],
}

impl<const CAP: usize> Upto<CAP> {
    /// The numbers as written.
    pub fn as_slice(&self) -> &[f64] {
        self.values.get(..self.len).unwrap_or(&[])
    }

    /// The numbers as written, to change in place.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        self.values.get_mut(..self.len).unwrap_or(&mut [])
    }
}

impl<'de, const CAP: usize> Deserialize<'de> for Upto<CAP> {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct AtMost<const CAP: usize>;
        impl<'de, const CAP: usize> Visitor<'de> for AtMost<CAP> {
            type Value = Upto<CAP>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of at most {CAP} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = Upto {
                    len: 0,
                    values: [0.0; CAP],
                };
                while let Some(v) = seq.next_element::<f64>()? {
                    let slot = out.values.get_mut(out.len).ok_or_else(|| {
                        de::Error::custom(format!("expected an array of at most {CAP} numbers"))
                    })?;
                    *slot = v;
                    out.len += 1;
                }
                Ok(out)
            }
        }
        d.deserialize_seq(AtMost::<CAP>)
    }
}
