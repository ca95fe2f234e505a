//! The line locator and gate: a linear scan of the URDF text, before `urdf-rs` builds its tree,
//! that bounds the document and keeps the line of every keyed element for the errors.

use std::collections::HashMap;

use crate::source::shown;

use super::UrdfError;

/// The lines of the URDF's elements by key: `robot`, `link[NAME]`, `joint[NAME]`,
/// `material[NAME]`, and their descendants `link[NAME].inertial.mass`, `joint[NAME].origin`, …
/// (every occurrence, in order).
///
/// `urdf-rs` keeps no positions, so the text is scanned here: tags are read with their
/// attributes (either quote style, any whitespace), comments, CDATA and processing instructions
/// are skipped, and only the `<link>`, `<joint>` and `<material>` elements that are children of
/// `<robot>` are keyed (a `<transmission>`'s `<joint>` is not).
///
/// The scan is also the robot file's gate, before `urdf-rs` builds its tree (whose depth its
/// recursion follows): it keeps a stack of open elements only, so its time and memory are linear
/// in the text and its own stack depth is constant, and it refuses
///
/// * elements nested deeper than [`MAX_XML_DEPTH`], more than [`MAX_XML_ELEMENTS`] elements, an
///   attribute value longer than [`MAX_ATTRIBUTE_BYTES`], an element or attribute name longer
///   than [`MAX_NAME_BYTES`];
/// * a root element other than `<robot>`, a second root element, a `<!DOCTYPE>` (or any other
///   `<!…>` declaration: entities are never expanded);
/// * a numeric attribute `urdf-rs` reads (see [`NUMERIC_ATTRIBUTES`]) that is not exactly its
///   count of numbers, anywhere in a keyed element — with its element, attribute and line.
#[derive(Debug, Default)]
pub(super) struct Lines {
    pub(super) by_key: HashMap<String, Vec<usize>>,
}

/// The deepest nesting of XML elements a robot file may have (a URDF needs 5: robot, link,
/// visual, geometry, mesh; extensions such as `<gazebo>` a few more).
pub const MAX_XML_DEPTH: usize = 32;

/// The most XML elements a robot file may have (the shipped Panda has 180).
pub const MAX_XML_ELEMENTS: usize = 20_000;

/// The longest attribute value of a robot file \[bytes\] (mesh paths are the long ones).
pub const MAX_ATTRIBUTE_BYTES: usize = 4_096;

/// The longest element or attribute name of a robot file, and the longest `name` attribute of a
/// link, joint or material \[bytes\].
pub const MAX_NAME_BYTES: usize = 256;

/// Elements deeper than this are not keyed (no URDF value `urdf-rs` reads is deeper), so that a
/// key's length does not grow with the nesting.
const KEYED_DEPTH: usize = 6;

/// The attributes `urdf-rs` reads as numbers, by element: (element, attribute, how many numbers).
pub const NUMERIC_ATTRIBUTES: [(&str, &str, usize); 32] = [
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("axis", "xyz", 3),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("box", "size", 3),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("capsule", "radius", 1),
    ("capsule", "length", 1),
    ("sphere", "radius", 1),
    ("mesh", "scale", 3),
    ("color", "rgba", 4),
    ("calibration", "rising", 1),
    ("calibration", "falling", 1),
    ("mimic", "multiplier", 1),
    ("mimic", "offset", 1),
    ("safety_controller", "soft_lower_limit", 1),
    ("safety_controller", "soft_upper_limit", 1),
    ("safety_controller", "k_position", 1),
    ("safety_controller", "k_velocity", 1),
];

impl Lines {
    pub(super) fn scan(text: &str) -> Result<Self, UrdfError> {
        const SKIPPED: [(&str, &str); 3] = [("<!--", "-->"), ("<![CDATA[", "]]>"), ("<?", "?>")];
        let fail = |line: usize, key: &str, message: String| UrdfError {
            line: Some(line),
            key: key.into(),
            message,
        };
        let mut by_key: HashMap<String, Vec<usize>> = HashMap::new();
        // The key of each open element (`None`: not keyed).
        let mut open: Vec<Option<String>> = Vec::new();
        let mut elements = 0_usize;
        let mut root_done = false;
        let mut line = 1;
        let mut rest = text;
        while let Some(lt) = rest.find('<') {
            let Some((before, tag_on)) = rest.split_at_checked(lt) else {
                break;
            };
            line += newlines(before);
            rest = tag_on;
            if let Some((_, close)) = SKIPPED.iter().find(|(o, _)| rest.starts_with(o)) {
                let Some((skipped, after)) = rest
                    .find(close)
                    .and_then(|end| rest.split_at_checked(end + close.len()))
                else {
                    break;
                };
                line += newlines(skipped);
                rest = after;
                continue;
            }
            if rest.starts_with("<!") {
                return Err(fail(
                    line,
                    "robot",
                    "a `<!…>` declaration (such as `<!DOCTYPE>`): robot files have none, and entities are not expanded".into(),
                ));
            }
            let Some((tag, after)) = tag_end(rest).and_then(|end| rest.split_at_checked(end + 1))
            else {
                break;
            };
            let start = line;
            line += newlines(tag);
            rest = after;
            let inner = tag
                .strip_prefix('<')
                .and_then(|t| t.strip_suffix('>'))
                .unwrap_or_default();
            if inner.starts_with('/') {
                open.pop();
                root_done |= open.is_empty();
                continue;
            }
            let (body, self_closing) = match inner.strip_suffix('/') {
                Some(b) => (b, true),
                None => (inner, false),
            };
            let name_end = body.find(char::is_whitespace).unwrap_or(body.len());
            let (name, attributes) = body.split_at_checked(name_end).unwrap_or((body, ""));
            elements += 1;
            if elements > MAX_XML_ELEMENTS {
                return Err(fail(
                    start,
                    "robot",
                    format!(
                        "more than {MAX_XML_ELEMENTS} XML elements: a robot file may have at most {MAX_XML_ELEMENTS}"
                    ),
                ));
            }
            if open.len() >= MAX_XML_DEPTH {
                return Err(fail(
                    start,
                    "robot",
                    format!(
                        "elements nested more than {MAX_XML_DEPTH} deep: a robot file may nest at most {MAX_XML_DEPTH}"
                    ),
                ));
            }
            if name.len() > MAX_NAME_BYTES {
                return Err(fail(
                    start,
                    "robot",
                    format!(
                        "an element name of {} bytes (`{}`): at most {MAX_NAME_BYTES} are allowed",
                        name.len(),
                        shown(name)
                    ),
                ));
            }
            if open.is_empty() {
                if root_done {
                    return Err(fail(
                        start,
                        "robot",
                        format!(
                            "a second root element `<{}>` after `</robot>`: a robot file holds one `<robot>` element",
                            shown(name)
                        ),
                    ));
                }
                if name != "robot" {
                    return Err(fail(
                        start,
                        "robot",
                        format!(
                            "the root element is `<{}>`: a robot file's root element must be `<robot>`",
                            shown(name)
                        ),
                    ));
                }
            }
            let mut pairs = Attributes(attributes);
            let mut element_name = None;
            for (attr, value) in pairs.by_ref() {
                if attr.len() > MAX_NAME_BYTES || value.len() > MAX_ATTRIBUTE_BYTES {
                    return Err(fail(
                        start,
                        "robot",
                        format!(
                            "attribute `{}` of `<{}>` is {} bytes long: at most {} are allowed",
                            shown(attr),
                            shown(name),
                            attr.len().max(value.len()),
                            if attr.len() > MAX_NAME_BYTES {
                                MAX_NAME_BYTES
                            } else {
                                MAX_ATTRIBUTE_BYTES
                            }
                        ),
                    ));
                }
                if attr == "name" {
                    let n = unescape(value);
                    if n.len() > MAX_NAME_BYTES {
                        return Err(fail(
                            start,
                            "robot",
                            format!(
                                "the name of a `<{}>` is {} bytes long (`{}`): names may have at most {MAX_NAME_BYTES}",
                                shown(name),
                                n.len(),
                                shown(&n)
                            ),
                        ));
                    }
                    element_name = Some(n);
                }
            }
            let key = match open.as_slice() {
                [] => Some("robot".to_string()),
                [_] => match name {
                    "link" | "joint" | "material" => element_name.map(|n| format!("{name}[{n}]")),
                    _ => None,
                },
                _ if open.len() >= KEYED_DEPTH => None,
                [.., Some(parent)] => Some(format!("{parent}.{name}")),
                [.., None] => None,
            };
            if let Some(k) = &key {
                by_key.entry(k.clone()).or_default().push(start);
                check_numbers(k, name, attributes).map_err(|(key, message)| UrdfError {
                    line: Some(start),
                    key,
                    message,
                })?;
            }
            if !self_closing {
                open.push(key);
            }
        }
        Ok(Self { by_key })
    }

    /// The line of `key`'s element, or of its nearest keyed ancestor (`link[a].inertial.mass`
    /// falls back to `link[a].inertial`, then `link[a]`): `None` when none is in the text.
    pub(super) fn of(&self, key: &str) -> Option<usize> {
        let mut k = key;
        loop {
            if let Some(line) = self.by_key.get(k).and_then(|l| l.first()) {
                return Some(*line);
            }
            let bracket = k.rfind(']').unwrap_or(0);
            let dot = k.rfind('.').filter(|d| *d > bracket)?;
            k = k.get(..dot)?;
        }
    }

    /// The line of the `n`-th (0-based) element keyed `key`.
    pub(super) fn nth(&self, key: &str, n: usize) -> Option<usize> {
        self.by_key.get(key).and_then(|l| l.get(n)).copied()
    }
}

fn newlines(s: &str) -> usize {
    s.bytes().filter(|b| *b == b'\n').count()
}

/// The byte index of the `>` closing the tag `s` starts with (outside quoted values).
fn tag_end(s: &str) -> Option<usize> {
    let mut quote = None;
    for (i, c) in s.char_indices() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '"' || c == '\'' => quote = Some(c),
            None if c == '>' => return Some(i),
            None => {}
        }
    }
    None
}

/// The `name="value"` pairs of a tag's attribute text (`a="1" b = '2'`), values as written
/// (not unescaped); it stops at the first pair it cannot read.
struct Attributes<'a>(&'a str);

impl<'a> Iterator for Attributes<'a> {
    type Item = (&'a str, &'a str);

    fn next(&mut self) -> Option<Self::Item> {
        let (name, after) = self.0.split_once('=')?;
        let after = after.trim_start();
        let quote = after.chars().next().filter(|c| *c == '"' || *c == '\'')?;
        let (value, after) = after.get(1..)?.split_once(quote)?;
        self.0 = after;
        Some((name.trim(), value))
    }
}

/// An attribute value with XML's five named entities replaced.
fn unescape(value: &str) -> String {
    value
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Checks the numeric attributes ([`NUMERIC_ATTRIBUTES`]) of the element `name` keyed `key`:
/// each exactly its count of numbers (as Rust's `f64` reads them; `urdf-rs` reads the same, but
/// silently drops a token that is no number from a vector). The error's key is
/// `KEY.ATTRIBUTE` for origins (`joint[j].origin.xyz`), the element's own key otherwise
/// (`joint[j].axis`, `link[l].inertial.mass`).
fn check_numbers(key: &str, name: &str, attributes: &str) -> Result<(), (String, String)> {
    for (attr, value) in Attributes(attributes) {
        let Some((_, _, count)) = NUMERIC_ATTRIBUTES
            .iter()
            .find(|(e, a, _)| *e == name && *a == attr)
        else {
            continue;
        };
        let value = unescape(value);
        let numbers = value.split_whitespace();
        let ok = if *count == 1 {
            value.trim().parse::<f64>().is_ok()
        } else {
            numbers.clone().count() == *count && numbers.clone().all(|t| t.parse::<f64>().is_ok())
        };
        if !ok {
            let at = if name == "origin" {
                format!("{key}.{attr}")
            } else {
                key.to_string()
            };
            let wanted = match count {
                1 => "a number".to_string(),
                3 => "three numbers".to_string(),
                n => format!("{n} numbers"),
            };
            return Err((
                at,
                format!(
                    "attribute `{attr}` of `<{name}>` is \"{}\", which is not {wanted}",
                    shown(&value)
                ),
            ));
        }
    }
    Ok(())
}
