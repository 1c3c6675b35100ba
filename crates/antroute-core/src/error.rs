//! The one error type of the engine. Every variant names where the problem is (file, key path and,
//! where known, line) and what is allowed, so that a user can fix the input without reading code.

use std::fmt;

/// Where in the input a problem was found: the file (or preset) and the key path, e.g. `radar[2].radius`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// File path or preset name; empty when the input did not come from a file.
    pub source: String,
    /// Dotted key path inside the document, e.g. `uav.turn_limit_deg`; empty for the whole document.
    pub field: String,
    /// 1-based line number, when the parser could tell.
    pub line: Option<usize>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts: Vec<String> = Vec::new();
        if !self.source.is_empty() {
            match self.line {
                Some(line) => parts.push(format!("{}:{}", self.source, line)),
                None => parts.push(self.source.clone()),
            }
        } else if let Some(line) = self.line {
            parts.push(format!("line {line}"));
        }
        if !self.field.is_empty() {
            parts.push(self.field.clone());
        }
        write!(f, "{}", parts.join(": "))
    }
}

/// Every way the engine can refuse a request.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum Error {
    /// The scenario (file, preset or value) is malformed or describes an impossible problem.
    #[error("{location}: {message}")]
    Scenario { location: Location, message: String },
    /// A planner parameter is unknown or out of its range.
    #[error("parameter `{field}`: {message}")]
    Parameter { field: String, message: String },
    /// A request exceeds a documented size limit; refused before any large allocation.
    #[error("{location}: {message}")]
    Limit { location: Location, message: String },
    /// The engine broke one of its own guarantees (for example a route that fails the checker).
    #[error("internal error: {0}")]
    Internal(String),
}

impl Error {
    pub(crate) fn scenario(
        source: &str,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error::Scenario {
            location: Location {
                source: source.to_string(),
                field: field.into(),
                line: None,
            },
            message: message.into(),
        }
    }

    pub(crate) fn parameter(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Parameter {
            field: field.into(),
            message: message.into(),
        }
    }

    pub(crate) fn limit(
        source: &str,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error::Limit {
            location: Location {
                source: source.to_string(),
                field: field.into(),
                line: None,
            },
            message: message.into(),
        }
    }

    /// Where in the input the problem is, for the errors that name a place in a scenario (a
    /// scenario's and a limit's), so that a caller that knows the file can name it.
    pub fn location_mut(&mut self) -> Option<&mut Location> {
        match self {
            Error::Scenario { location, .. } | Error::Limit { location, .. } => Some(location),
            Error::Parameter { .. } | Error::Internal(_) => None,
        }
    }
}

/// A number as messages show it: as written for ordinary magnitudes (`3`, `-1`, `0.25`), in
/// scientific notation for very large or very small ones (`1e308`, `-2.5e-200`, never 309 digits),
/// and `NaN`, `inf`, `-inf`. Every message that repeats a number the user gave goes through this.
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-4..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Two numbers as `[x, y]`, each as [`num`] writes it.
pub fn pair(v: [f64; 2]) -> String {
    format!("[{}, {}]", num(v[0]), num(v[1]))
}

/// Splits serde_json's ` at line L column C` off a message: the message without it, and L (0 when
/// the error is not tied to a place, e.g. a missing key, is reported as no line).
pub(crate) fn split_json_position(message: &str) -> (&str, Option<usize>) {
    let Some((head, tail)) = message.rsplit_once(" at line ") else {
        return (message, None);
    };
    let Some((line, column)) = tail.split_once(" column ") else {
        return (message, None);
    };
    match (line.parse::<usize>(), column.parse::<usize>()) {
        (Ok(line), Ok(_)) => (head, (line > 0).then_some(line)),
        _ => (message, None),
    }
}

/// Rewrites serde's messages in the user's terms: an unknown key gets the nearest known key as a
/// suggestion, and type errors say what is allowed. Other messages pass through unchanged.
pub(crate) fn humanize(message: &str) -> String {
    let message = &compact_floats(message);
    if let Some(rest) = message.strip_prefix("unknown field `") {
        return unknown_key(rest).unwrap_or_else(|| message.to_string());
    }
    if message.starts_with("missing field `") {
        return "this required key is missing".to_string();
    }
    let got = |m: &str| {
        m.split_once(": ")
            .map(|(_, v)| v.split(", expected").next().unwrap_or(v).to_string())
            .unwrap_or_default()
    };
    for (suffix, allowed) in [
        ("expected i64", "a whole number"),
        ("expected u32", "a whole number of at least 0"),
        ("expected usize", "a whole number of at least 0"),
        ("expected u64", "a whole number of at least 0"),
        ("expected f64", "a number"),
        ("expected f32", "a number"),
        ("expected a boolean", "true or false"),
        ("expected a string", "a string"),
    ] {
        if message.ends_with(suffix) {
            return format!("must be {allowed}, got {}", got(message));
        }
    }
    if let Some(rest) = message.strip_prefix("invalid length ")
        && let Some((n, want)) = rest.split_once(", expected ")
    {
        let unit = if n == "1" { "value" } else { "values" };
        return format!("must be {want}, got {n} {unit}");
    }
    message.to_string()
}

/// serde's rendering of a float the user gave, when long (`floating point `1000...0.0``, all 309
/// digits of 1e308), rewritten compactly by [`num`]; short ones such as `50.0` stay as they are.
fn compact_floats(message: &str) -> String {
    const TAG: &str = "floating point `";
    let Some(start) = message.find(TAG).map(|i| i + TAG.len()) else {
        return message.to_string();
    };
    let Some(len) = message[start..].find('`') else {
        return message.to_string();
    };
    match message[start..start + len].parse::<f64>() {
        Ok(v) if len > 24 => format!("{}{}{}", &message[..start], num(v), &message[start + len..]),
        _ => message.to_string(),
    }
}

fn unknown_key(rest: &str) -> Option<String> {
    let end = rest.find('`')?;
    let unknown = &rest[..end];
    let known: Vec<&str> = rest[end..].split('`').skip(2).step_by(2).collect();
    let nearest = known
        .iter()
        .map(|k| (strsim::normalized_damerau_levenshtein(unknown, k), *k))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .filter(|(similarity, _)| *similarity >= 0.5);
    let allowed = known.join(", ");
    Some(match nearest {
        Some((_, k)) => {
            format!("unknown key `{unknown}`; did you mean `{k}`? (allowed: {allowed})")
        }
        None if known.is_empty() => format!("unknown key `{unknown}`: no keys are allowed here"),
        None => format!("unknown key `{unknown}` (allowed: {allowed})"),
    })
}

/// Result type of the engine.
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_positions_are_split_off_and_the_rest_humanised() {
        let raw = r#"invalid type: string "3", expected f64 at line 4 column 42"#;
        let (message, line) = split_json_position(raw);
        assert_eq!(line, Some(4));
        assert_eq!(humanize(message), r#"must be a number, got string "3""#);
        assert_eq!(split_json_position("no position"), ("no position", None));
        assert_eq!(
            split_json_position("missing field `map` at line 0 column 0"),
            ("missing field `map`", None)
        );
    }
}
