//! Loading a scenario from TOML or JSON text or a file, with each error located at the file, line
//! and field it is about; and writing it back as TOML.

use super::{Scenario, input};
use crate::error::{Error, Location, Result};
use std::path::Path;

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The line of a key path such as `radar[2].radius` in TOML text: of the value itself, or of the
/// deepest table on the way when the key is absent (a default that was refused).
fn field_line(text: &str, field: &str) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let mut span = None;
    let parts: Vec<&str> = field.split('.').filter(|p| !p.is_empty()).collect();
    for (i, part) in parts.iter().enumerate() {
        let (name, index) = match part.find('[') {
            Some(b) => (
                &part[..b],
                part[b + 1..part.len() - 1].parse::<usize>().ok(),
            ),
            None => (*part, None),
        };
        let Some((_, mut value)) = table.iter().find(|(k, _)| k.get_ref().as_ref() == name) else {
            break;
        };
        span = Some(value.span());
        if let Some(ix) = index {
            match value.get_ref() {
                DeValue::Array(items) if ix < items.len() => {
                    value = &items[ix];
                    span = Some(value.span());
                }
                _ => break,
            }
        }
        match value.get_ref() {
            DeValue::Table(t) if i + 1 < parts.len() => table = t,
            _ => break,
        }
    }
    span.map(|s| line_of(text, s.start))
}

impl Scenario {
    /// Parses and validates a scenario from TOML text; `source` names the file in error messages.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Scenario> {
        let located = |mut field: String, err: toml::de::Error| {
            let raw = err.message().trim();
            let mut message = crate::error::humanize(raw);
            if let Some(name) = raw
                .strip_prefix("missing field `")
                .map(|r| r.trim_end_matches('`'))
            {
                field = if field.is_empty() {
                    name.to_string()
                } else {
                    format!("{field}.{name}")
                };
            }
            message = whole_number_rule(&field, message);
            if raw == "duplicate key"
                && let Some(span) = err.span()
                && let Some(key) = text.get(span.clone())
            {
                message = format!("the key `{}` is given twice", key.trim());
            }
            Error::Scenario {
                location: Location {
                    source: source.to_string(),
                    field,
                    line: err.span().map(|s| line_of(text, s.start)),
                },
                message,
            }
        };
        input::precheck(text, source, 0)?;
        let de = toml::Deserializer::parse(text).map_err(|e| located(String::new(), e))?;
        let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { String::new() } else { path };
            located(field, e.into_inner())
        })?;
        if scenario
            .terrain
            .as_ref()
            .is_some_and(|t| t.heights_m.is_some())
        {
            return Err(Error::Scenario {
                location: Location {
                    source: source.to_string(),
                    field: "terrain.heights_m".to_string(),
                    line: field_line(text, "terrain.heights_m"),
                },
                message: "is not written in TOML: give the elevation file as terrain.dem (the \
                 Python package reads it)"
                    .to_string(),
            });
        }
        if let Some(i) = scenario.obstacles.iter().position(|o| o.cells.is_some()) {
            let field = format!("obstacles[{i}].cells");
            return Err(Error::Scenario {
                location: Location {
                    source: source.to_string(),
                    line: field_line(text, &field),
                    field,
                },
                message: "is not written in TOML: give the raster file as raster (the Python \
                 package reads it)"
                    .to_string(),
            });
        }
        scenario.validate(source).map_err(|e| match e {
            Error::Scenario {
                mut location,
                message,
            } => {
                location.line = field_line(text, &location.field);
                Error::Scenario { location, message }
            }
            Error::Limit {
                mut location,
                message,
            } => {
                location.line = field_line(text, &location.field);
                Error::Limit { location, message }
            }
            other => other,
        })?;
        Ok(scenario)
    }

    /// Parses and validates a scenario from a JSON object with the TOML keys (as `to_json` and the
    /// geographic loaders write it); `source` names it in error messages.
    pub fn from_json_str(text: &str, source: &str) -> Result<Scenario> {
        // a JSON definition may carry the DEM's heights: one value per grid point, one per row
        let heights = super::MAX_DEM_POINTS + 2 * super::MAX_MAP_SIDE as usize;
        input::precheck(text, source, heights)?;
        let mut de = serde_json::Deserializer::from_str(text);
        let scenario: Scenario = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let mut field = if path == "." { String::new() } else { path };
            let raw = e.inner().to_string();
            let (raw, line) = crate::error::split_json_position(&raw);
            if let Some(name) = raw
                .strip_prefix("missing field `")
                .map(|r| r.trim_end_matches('`'))
            {
                field = if field.is_empty() {
                    name.to_string()
                } else {
                    format!("{field}.{name}")
                };
            }
            let message = whole_number_rule(&field, crate::error::humanize(raw));
            Error::Scenario {
                location: Location {
                    source: source.to_string(),
                    field,
                    line,
                },
                message,
            }
        })?;
        scenario.validate(source)?;
        Ok(scenario)
    }

    /// Reads, parses and validates a scenario file: a regular file of at most
    /// [`MAX_SCENARIO_BYTES`](super::MAX_SCENARIO_BYTES), refused before reading otherwise.
    pub fn from_file(path: &Path) -> Result<Scenario> {
        let text = input::read_text(path)?;
        Scenario::from_toml_str(&text, &path.display().to_string())
    }

    /// The scenario as TOML text that `from_toml_str` reads back to an equal scenario, except
    /// for the DEM's heights and the rasters' cells: TOML keeps the `terrain.dem` and the
    /// `obstacles[i].raster` they are read from.
    pub fn to_toml(&self) -> String {
        let text = |s: &Scenario| toml::to_string(s).expect("a scenario always serialises to TOML");
        let heights = self.terrain.as_ref().is_some_and(|t| t.heights_m.is_some());
        let cells = self.obstacles.iter().any(|o| o.cells.is_some());
        if !(heights || cells) {
            return text(self);
        }
        let mut without = self.clone(); // the heights and bits are shared, not copied
        if let Some(t) = &mut without.terrain {
            t.heights_m = None;
        }
        for o in &mut without.obstacles {
            o.cells = None;
        }
        text(&without)
    }

    /// The scenario as one JSON object with the TOML keys, and the DEM's heights in
    /// `terrain.heights_m`: `from_json_str` reads it back to an equal scenario.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scenario always serialises to JSON")
    }
}

/// The allowed values of the whole-number keys, where serde's own wording ("a whole number of
/// at least 0" for a `u32`) would mislead.
fn whole_number_rule(field: &str, message: String) -> String {
    let rule = match field {
        "map.cells[0]" | "map.cells[1]" => {
            format!("a whole number from 2 to {}", super::MAX_MAP_SIDE)
        }
        "uav.headings" => "8 or 16".to_string(),
        _ => return message,
    };
    match message
        .strip_prefix("must be a whole number")
        .and_then(|rest| rest.split_once(", got "))
    {
        Some((_, got)) => format!("must be {rule}, got {got}"),
        None => message,
    }
}
