//! What each planner parameter allows, in one table per planner: the same rule checks the JSON a
//! user gave (before it is read, so that `50.0`, `0` and `"3"` for a whole number all get the
//! same message) and the typed parameters (`validate`).

use crate::error::{Error, Location, Result};

/// What one parameter allows.
pub(crate) enum Allowed {
    /// A whole number in `min..=max`; above `max` a `Limit` error when `limit` (a documented
    /// size limit) and a `Parameter` error otherwise. `note` follows the range in the message.
    Whole {
        min: u64,
        max: u64,
        limit: bool,
        note: &'static str,
    },
    /// A number for which `ok` holds (never NaN or infinite); `shown` says which, e.g. `in [0, 20]`.
    Number {
        ok: fn(f64) -> bool,
        shown: &'static str,
    },
}

/// One parameter of `P`: its key, what it allows, and its value in typed parameters (None for
/// an optional parameter left empty).
pub(crate) struct Rule<P> {
    pub field: &'static str,
    pub allowed: Allowed,
    pub get: fn(&P) -> Option<f64>,
}

/// The spellings of the non-finite numbers that JSON has no literal for. Python's `json.dumps`
/// writes them bare (`NaN`); the binding passes them on as these strings, which a number
/// parameter's rule reads as the number they spell (and refuses by name).
pub const NON_FINITE: [(&str, f64); 3] = [
    ("NaN", f64::NAN),
    ("Infinity", f64::INFINITY),
    ("-Infinity", f64::NEG_INFINITY),
];

fn non_finite(v: &serde_json::Value) -> Option<f64> {
    let s = v.as_str()?;
    NON_FINITE.iter().find(|(n, _)| *n == s).map(|(_, x)| *x)
}

/// A number as the messages show it: large ones with an exponent.
fn shown(x: f64) -> String {
    if x.is_finite() && x.abs() >= 1e9 {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

fn refuse(field: &str, allowed: &Allowed, got: &str, above_limit: bool) -> Error {
    let message = match allowed {
        Allowed::Whole { min, max, note, .. } => {
            format!("must be a whole number from {min} to {max}{note}, got {got}")
        }
        Allowed::Number { shown, .. } => format!("must be {shown}, got {got}"),
    };
    if above_limit {
        Error::Limit {
            location: Location {
                source: String::new(),
                field: field.to_string(),
                line: None,
            },
            message,
        }
    } else {
        Error::parameter(field, message)
    }
}

/// Checks the values given in `map` (a planner's parameters as JSON, defaults filled in) against
/// `rules`. A number field given something other than a number or a non-finite spelling is left
/// to the reader, which names the type.
pub(crate) fn check_json<P>(
    rules: &[Rule<P>],
    map: &serde_json::Map<String, serde_json::Value>,
) -> Result<()> {
    for rule in rules {
        let Some(v) = map.get(rule.field).filter(|v| !v.is_null()) else {
            continue;
        };
        match &rule.allowed {
            Allowed::Whole {
                min, max, limit, ..
            } => match v.as_u64() {
                Some(n) if (*min..=*max).contains(&n) => {}
                Some(n) => {
                    return Err(refuse(
                        rule.field,
                        &rule.allowed,
                        &n.to_string(),
                        *limit && n > *max,
                    ));
                }
                None => {
                    let got = non_finite(v).map_or_else(|| v.to_string(), shown);
                    return Err(refuse(rule.field, &rule.allowed, &got, false));
                }
            },
            Allowed::Number { ok, .. } => {
                if let Some(x) = v.as_f64().or_else(|| non_finite(v))
                    && !ok(x)
                {
                    return Err(refuse(rule.field, &rule.allowed, &shown(x), false));
                }
            }
        }
    }
    Ok(())
}

/// Checks typed parameters against `rules`.
pub(crate) fn check_typed<P>(rules: &[Rule<P>], params: &P) -> Result<()> {
    for rule in rules {
        let Some(x) = (rule.get)(params) else {
            continue;
        };
        match &rule.allowed {
            Allowed::Whole {
                min, max, limit, ..
            } => {
                if !(x >= *min as f64 && x <= *max as f64) {
                    return Err(refuse(
                        rule.field,
                        &rule.allowed,
                        &shown(x),
                        *limit && x > *max as f64,
                    ));
                }
            }
            Allowed::Number { ok, .. } => {
                if !ok(x) {
                    return Err(refuse(rule.field, &rule.allowed, &shown(x), false));
                }
            }
        }
    }
    Ok(())
}
