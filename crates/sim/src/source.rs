//! Scenario text and its errors: reading a file safely, locating a key's line, and arrays that
//! must have exactly their length.

use std::fmt;
use std::io::Read as _;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, IgnoredAny, SeqAccess, Visitor};

use crate::limits::MAX_SCENARIO_BYTES;

/// A scenario that could not be read, parsed or validated. The message names the file (the
/// scenario, or a robot file it names), the key and (where the key is in the file) the line.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// What the file is: the scenario itself, or a robot file it names.
    pub kind: FileKind,
    /// The file's name (its path, or `paper.toml` for the built-in scenario).
    pub file: String,
    /// The 1-based line of the offending key or element, when known.
    pub line: Option<usize>,
    /// The offending key, when one is at fault: dotted for a scenario's (`dsac.gamma_e`,
    /// `plant.urdf`; a key outside any section is bare), as the robot file's error names it for
    /// a robot file's ([`UrdfError::key`](crate::robot::urdf::UrdfError)). `None` for an error
    /// about a whole file or section.
    pub key: Option<String>,
    /// What is wrong, in words: the text after `FILE, line L: ` (it names the key too, as
    /// `[section] key: …`).
    pub message: String,
}

/// The files a scenario brings in, as messages name them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum FileKind {
    /// The scenario file (TOML).
    #[default]
    Scenario,
    /// A robot file (URDF) named by `[plant] urdf`.
    Robot,
}

impl FileKind {
    /// The file's kind in words: `scenario`, `robot file`.
    pub fn noun(self) -> &'static str {
        match self {
            FileKind::Scenario => "scenario",
            FileKind::Robot => "robot file",
        }
    }

    /// What a file of this kind must be, for the refusal of anything else.
    fn must_be(self) -> &'static str {
        match self {
            FileKind::Scenario => "a scenario must be a TOML file",
            FileKind::Robot => "a robot file must be a URDF (XML) file",
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let noun = self.kind.noun();
        match self.line {
            Some(l) => write!(f, "{noun} {}, line {l}: {}", self.file, self.message),
            None => write!(f, "{noun} {}: {}", self.file, self.message),
        }
    }
}

/// `text` as a message shows it: whole when it is short, else its first
/// [`SHOWN_CHARS`] characters, an ellipsis and its length — a name of half a megabyte is not
/// echoed into an error — with control characters escaped (`\n`, `\t`, `\u{1b}`), so the
/// message stays one line (an XML attribute or a TOML string may hold a raw newline).
pub fn shown(text: &str) -> std::borrow::Cow<'_, str> {
    let cut = text.char_indices().nth(SHOWN_CHARS).map(|(i, _)| i);
    let head = cut.and_then(|i| text.get(..i)).unwrap_or(text);
    match cut {
        None => escaped(head),
        Some(_) => format!("{}… ({} bytes in all)", escaped(head), text.len()).into(),
    }
}

/// `text` with its control characters escaped (`\n`, `\u{0}`, …), so that a message quoting
/// it stays on one line; borrowed when it has none.
pub fn escaped(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return text.into();
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out.into()
}

/// The most characters of a user's string that [`shown`] keeps.
pub const SHOWN_CHARS: usize = 64;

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
        Self::read_as(path, FileKind::Scenario)
    }

    /// [`read`](Self::read) for a file of `kind` (the messages name it so).
    pub fn read_as(path: &Path, kind: FileKind) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        let noun = kind.noun();
        let fail = |message: String| ScenarioError {
            kind,
            file: file.clone(),
            line: None,
            key: None,
            message,
        };
        let meta =
            std::fs::metadata(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if !meta.is_file() {
            return Err(fail(format!(
                "not a regular file (a {}); {}",
                kind_of(&meta.file_type()),
                kind.must_be()
            )));
        }
        if meta.len() > MAX_SCENARIO_BYTES {
            return Err(fail(format!(
                "the file is {} bytes, more than the {MAX_SCENARIO_BYTES} a {noun} may have",
                meta.len()
            )));
        }
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SCENARIO_BYTES + 1).read_to_end(&mut bytes))
            .map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if bytes.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(fail(format!(
                "the file grew past the {MAX_SCENARIO_BYTES} bytes a {noun} may have while it was read"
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

    /// An error at `[section] key`: on the key's line when the key is written in the file, else
    /// on the line of the `[section]` header (a key that is missing, or whose default is at
    /// fault, is the section's to set).
    pub fn error(&self, section: &str, key: &str, message: impl fmt::Display) -> ScenarioError {
        ScenarioError {
            kind: FileKind::Scenario,
            file: self.file.clone(),
            line: locate(&self.text, section, key).or_else(|| locate_section(&self.text, section)),
            key: Some(format!("{section}.{key}")),
            message: format!("[{section}] {key}: {message}"),
        }
    }

    /// An error about the whole `[section]`, on the line of its header.
    pub fn section_error(&self, section: &str, message: impl fmt::Display) -> ScenarioError {
        ScenarioError {
            kind: FileKind::Scenario,
            file: self.file.clone(),
            line: locate_section(&self.text, section),
            key: None,
            message: format!("[{section}]: {message}"),
        }
    }

    /// Another key of this scenario, as a message about two keys names it: `` `[section] key`,
    /// line L `` (no line when the key is not written).
    pub fn key_line(&self, section: &str, key: &str) -> String {
        match locate(&self.text, section, key) {
            Some(line) => format!("`[{section}] {key}`, line {line}"),
            None => format!("`[{section}] {key}`"),
        }
    }

    /// Where `[section] key` is written, as a message about another file names it: `scenario
    /// FILE, line L` (the section's header line when the key is not written; no line when
    /// neither is).
    pub fn place(&self, section: &str, key: &str) -> String {
        match locate(&self.text, section, key).or_else(|| locate_section(&self.text, section)) {
            Some(l) => format!("scenario {}, line {l}", self.file),
            None => format!("scenario {}", self.file),
        }
    }

    /// The error of a TOML parse or schema failure, with its line and the key on that line.
    pub fn parse_error(&self, e: &toml::de::Error) -> ScenarioError {
        let line = e.span().map(|s| line_of(&self.text, s.start));
        let message = e.message().trim();
        let at = line.and_then(|l| key_at(&self.text, l));
        let message = match &at {
            Some((section, key)) => {
                let named = match section {
                    Some(s) => format!("[{s}] {key}"),
                    None => key.clone(),
                };
                if message.contains(&named) {
                    message.to_string()
                } else {
                    format!("{named}: {message}")
                }
            }
            None => message.to_string(),
        };
        ScenarioError {
            kind: FileKind::Scenario,
            file: self.file.clone(),
            line,
            key: at.map(|(section, key)| match section {
                Some(s) => format!("{s}.{key}"),
                None => key,
            }),
            message,
        }
    }
}

/// How a file a scenario names (a URDF robot) is read: [`Source::read_as`] a
/// [`FileKind::Robot`] on the desktop ([`read_robot_file`]).
pub type ReadFile<'a> = &'a dyn Fn(&Path) -> Result<Source, ScenarioError>;

/// Reads a robot file from disk: the desktop's [`ReadFile`].
pub fn read_robot_file(path: &Path) -> Result<Source, ScenarioError> {
    Source::read_as(path, FileKind::Robot)
}

/// The line of the header `[section]`.
pub fn locate_section(text: &str, section: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            l.split('#')
                .next()
                .unwrap_or_default()
                .trim()
                .strip_prefix('[')
                .and_then(|h| h.strip_suffix(']'))
                .is_some_and(|h| h.trim() == section)
        })
        .map(|i| i + 1)
}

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
fn key_at(source: &str, line: usize) -> Option<(Option<String>, String)> {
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
    Some((
        section.map(|s| s.trim().to_string()),
        key.trim().to_string(),
    ))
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

/// An array of exactly `N` numbers (or of `N` other arrays, `T`) in a scenario file: a shorter
/// or longer array is an error that says how many are expected (serde's own arrays ignore extra
/// elements).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed<const N: usize, T = f64>(pub [T; N]);

/// What a [`Fixed`] array holds, as its errors name it.
pub trait Element: Copy + Default {
    /// The elements in words, plural: `numbers`, `arrays of 3 numbers`.
    fn plural() -> String;
}

impl Element for f64 {
    fn plural() -> String {
        "numbers".into()
    }
}

impl<const M: usize, T: Element> Element for Fixed<M, T> {
    fn plural() -> String {
        format!("arrays of {M} {}", T::plural())
    }
}

impl<const N: usize, T: Element> Default for Fixed<N, T> {
    fn default() -> Self {
        Fixed([T::default(); N])
    }
}

impl<'de, const N: usize, T: Element + Deserialize<'de>> Deserialize<'de> for Fixed<N, T> {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Exact<const N: usize, T>(std::marker::PhantomData<T>);
        impl<'de, const N: usize, T: Element + Deserialize<'de>> Visitor<'de> for Exact<N, T> {
            type Value = Fixed<N, T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of {N} {}", T::plural())
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut values = [T::default(); N];
                for (i, v) in values.iter_mut().enumerate() {
                    *v = seq.next_element()?.ok_or_else(|| {
                        de::Error::custom(format!(
                            "expected an array of {N} {}, found {i} element(s)",
                            T::plural()
                        ))
                    })?;
                }
                let mut extra = 0_usize;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    extra += 1;
                }
                if extra > 0 {
                    return Err(de::Error::custom(format!(
                        "expected an array of {N} {}, found {} elements",
                        T::plural(),
                        N + extra
                    )));
                }
                Ok(Fixed(values))
            }
        }
        d.deserialize_seq(Exact::<N, T>(std::marker::PhantomData))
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

    #[derive(Debug, Deserialize)]
    struct Plane {
        #[allow(dead_code)]
        plane: Fixed<2, Fixed<3>>,
    }

    #[test]
    fn nested_fixed_arrays_take_exactly_their_lengths() {
        let ok: Plane = toml::from_str("plane = [[1, 0, 0], [0, 1, 0]]").unwrap();
        assert_eq!(ok.plane.0[1], Fixed([0.0, 1.0, 0.0]));
        for (text, wanted) in [
            (
                "plane = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]",
                "expected an array of 2 arrays of 3 numbers, found 3 elements",
            ),
            (
                "plane = [[1, 0, 0]]",
                "expected an array of 2 arrays of 3 numbers, found 1 element",
            ),
            (
                "plane = [[1, 0, 0], [0, 1]]",
                "expected an array of 3 numbers, found 2 element",
            ),
        ] {
            let e = toml::from_str::<Plane>(text).unwrap_err().to_string();
            assert!(e.contains(wanted), "{text}: {e}");
        }
    }

    #[test]
    fn long_strings_are_shown_cut_with_their_length() {
        assert_eq!(shown("panda"), "panda");
        let long = "é".repeat(10_000);
        let cut = shown(&long);
        assert!(cut.starts_with(&"é".repeat(SHOWN_CHARS)), "{cut}");
        assert!(cut.ends_with("… (20000 bytes in all)"), "{cut}");
        assert!(cut.len() < 200);
    }

    #[test]
    fn control_characters_are_shown_escaped_on_one_line() {
        // What the urdf_parse fuzz target found: an attribute value with a raw newline.
        assert_eq!(shown("0 0 ^2\n  (docs"), "0 0 ^2\\n  (docs");
        assert_eq!(shown("a\tb\u{1b}"), "a\\tb\\u{1b}");
        let long = format!("{}\n{}", "x".repeat(10), "y".repeat(100));
        let cut = shown(&long);
        assert!(!cut.contains('\n') && cut.contains("\\n"), "{cut}");
        assert!(cut.ends_with("… (111 bytes in all)"), "{cut}");
    }

    #[test]
    fn errors_of_unwritten_keys_fall_back_to_their_section_header() {
        let src = Source {
            file: "s.toml".into(),
            text: "[sim]\ndt = 1\n\n[plant] # the arm\nurdf = \"r.urdf\"\n".into(),
        };
        assert_eq!(src.error("plant", "urdf", "x").line, Some(5));
        assert_eq!(src.error("plant", "q0", "x").line, Some(4));
        assert_eq!(src.error("faults", "q0", "x").line, None);
        assert_eq!(src.place("plant", "urdf"), "scenario s.toml, line 5");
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
