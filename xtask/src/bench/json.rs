//! Just enough JSON for criterion's `estimates.json` and `benchmark.json` and the peers' timer
//! output (xtask has no dependencies): objects split into `(key, raw value)` fields, strings and
//! numbers read from those raw values. Strings (with escapes) and nesting are skipped correctly;
//! nothing else is validated.

/// The `(key, raw value)` pairs of a JSON object, values as unparsed text; `None` if `json` is not
/// an object.
pub(super) fn object_fields(json: &str) -> Option<Vec<(String, &str)>> {
    let s = json.trim();
    let body = s.strip_prefix('{')?.strip_suffix('}')?;
    let mut fields = Vec::new();
    let mut rest = body.trim_start();
    while !rest.is_empty() {
        let (key, after) = split_string(rest)?;
        let after = after.trim_start().strip_prefix(':')?.trim_start();
        let end = value_end(after)?;
        let (value, tail) = after.split_at(end);
        fields.push((key, value.trim()));
        rest = tail.trim_start();
        rest = rest.strip_prefix(',').unwrap_or(rest).trim_start();
    }
    Some(fields)
}

/// The raw value of field `name`, if present.
pub(super) fn field<'a>(fields: &[(String, &'a str)], name: &str) -> Option<&'a str> {
    fields.iter().find(|(k, _)| k == name).map(|(_, v)| *v)
}

/// A JSON string at the start of `s` (unescaping `\"` and `\\` only): (contents, rest).
fn split_string(s: &str) -> Option<(String, &str)> {
    let body = s.strip_prefix('"')?;
    let mut out = String::new();
    let mut escaped = false;
    for (i, ch) in body.char_indices() {
        match (escaped, ch) {
            (true, c) => {
                out.push(c);
                escaped = false;
            }
            (false, '\\') => escaped = true,
            (false, '"') => return Some((out, body.get(i + 1..)?)),
            (false, c) => out.push(c),
        }
    }
    None
}

/// A raw JSON string value's contents (`None` for anything that is not a string).
pub(super) fn string_value(raw: &str) -> Option<String> {
    split_string(raw.trim()).map(|(s, _)| s)
}

/// The byte length of the JSON value at the start of `s` (up to the `,` or end that follows it).
fn value_end(s: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    for (i, ch) in s.char_indices() {
        if in_string {
            match (escaped, ch) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_string = false,
                _ => {}
            }
            continue;
        }
        match ch {
            '"' => in_string = true,
            '{' | '[' => depth += 1,
            '}' | ']' => depth = depth.checked_sub(1)?,
            ',' if depth == 0 => return Some(i),
            _ => {}
        }
    }
    (depth == 0 && !in_string).then_some(s.len())
}

/// A finite JSON number (`null` and anything else give `None`).
pub(super) fn number(raw: &str) -> Option<f64> {
    raw.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_with_strings_and_nesting_split_into_fields() {
        let f = object_fields(r#"{"a": "x,\"}y", "b": [1, {"c": 2}], "target_directory":"/t d"}"#)
            .unwrap();
        assert_eq!(f.len(), 3);
        assert_eq!(string_value(field(&f, "a").unwrap()).unwrap(), "x,\"}y");
        assert_eq!(field(&f, "b").unwrap(), r#"[1, {"c": 2}]"#);
        assert_eq!(
            string_value(field(&f, "target_directory").unwrap()).unwrap(),
            "/t d"
        );
    }

    #[test]
    fn what_is_not_an_object_or_a_number_is_refused() {
        assert!(object_fields("[1, 2]").is_none());
        assert!(object_fields(r#"{"a": [1, 2}"#).is_none());
        assert_eq!(number(" 5.9e1 "), Some(59.0));
        assert_eq!(number("null"), None);
        assert_eq!(number("NaN"), None);
        assert_eq!(string_value("12"), None);
    }
}
