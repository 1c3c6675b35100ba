//! Reading a scenario's text with its work bounded before the parser runs: the file's size and
//! kind, and a pre-scan that counts radars, zones and values (a TOML parse holds about 2 kB per
//! radar).

use super::{MAX_NO_FLY_ZONES, MAX_PEAKS, MAX_RADARS, MAX_TOTAL_VERTICES};
use crate::error::{Error, Location, Result};
use std::io::Read;
use std::path::Path;

/// Largest scenario text read, bytes (64 MiB), from a file or a string.
pub const MAX_SCENARIO_BYTES: usize = 64 << 20;
/// Most values (keys, array items and tables) a scenario's text may hold: enough for the largest
/// scenario the limits accept (100,000 radars of 6 values and 1,000,000 vertices of 3).
pub const MAX_SCENARIO_VALUES: usize = 4_000_000;

/// The text of a scenario file, refused before reading when it is not a regular file (a device
/// such as /dev/zero, a pipe or a folder) or larger than [`MAX_SCENARIO_BYTES`].
pub fn read_text(path: &Path) -> Result<String> {
    let source = path.display().to_string();
    let cannot =
        |e: std::io::Error| Error::scenario(&source, "", format!("cannot read the file: {e}"));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let meta = file.metadata().map_err(cannot)?;
    if !meta.is_file() {
        return Err(Error::limit(
            &source,
            "",
            "not a regular file (a device, pipe or folder); give a scenario file",
        ));
    }
    if meta.len() > MAX_SCENARIO_BYTES as u64 {
        return Err(Error::limit(
            &source,
            "",
            format!(
                "the file is {} bytes; scenario files of at most {} MiB ({MAX_SCENARIO_BYTES} \
                 bytes) are read",
                meta.len(),
                MAX_SCENARIO_BYTES >> 20
            ),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_SCENARIO_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() > MAX_SCENARIO_BYTES {
        return Err(Error::limit(
            &source,
            "",
            format!(
                "the file grew past {} MiB while being read",
                MAX_SCENARIO_BYTES >> 20
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        Error::scenario(
            &source,
            "",
            format!(
                "not UTF-8 text: invalid byte at byte {}",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// What the pre-scan counts outside strings and comments.
#[derive(Debug, Default, PartialEq)]
struct Counts {
    /// `[[radar]]` headers, and the line of the first.
    radar_headers: usize,
    first_radar_line: usize,
    /// `[[no_fly]]` headers, and the line of the first.
    zone_headers: usize,
    first_zone_line: usize,
    /// `[[terrain.peak]]` headers, and the line of the first.
    peak_headers: usize,
    first_peak_line: usize,
    /// Inline tables `{ ... }` (JSON objects).
    inline_tables: usize,
    /// Keys (`=`, `:`), array items (`,`), arrays and tables.
    values: usize,
}

/// One pass over TOML or JSON text that counts tables and values without building anything;
/// strings (all four TOML kinds, and JSON's) and comments are skipped.
fn scan(text: &str) -> Counts {
    let b = text.as_bytes();
    let mut c = Counts::default();
    let (mut i, mut line, mut depth) = (0usize, 1usize, 0usize);
    let mut line_start = true; // only blanks since the last newline
    while i < b.len() {
        let ch = b[i];
        match ch {
            b'\n' => {
                line += 1;
                line_start = true;
                i += 1;
                continue;
            }
            b' ' | b'\t' | b'\r' => {
                i += 1;
                continue;
            }
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' | b'\'' => {
                let triple = b[i..].starts_with(if ch == b'"' { b"\"\"\"" } else { b"'''" });
                i += if triple { 3 } else { 1 };
                while i < b.len() {
                    if ch == b'"' && b[i] == b'\\' {
                        i += 2;
                        continue;
                    }
                    if b[i] == b'\n' {
                        if !triple {
                            break; // an unterminated string: the parser will say so
                        }
                        line += 1;
                    }
                    if b[i] == ch && (!triple || b[i..].starts_with(&[ch, ch, ch])) {
                        i += if triple { 3 } else { 1 };
                        break;
                    }
                    i += 1;
                }
                line_start = false;
                continue;
            }
            b'[' if line_start && depth == 0 => {
                // a table header; `[[name]]` starts one more table of the array `name`
                let array = b.get(i + 1) == Some(&b'[');
                let end = text[i..].find(['\n', '#']).map_or(b.len(), |e| i + e);
                if array {
                    let name = text[i + 2..end]
                        .split("]]")
                        .next()
                        .unwrap_or("")
                        .trim()
                        .trim_matches(['"', '\'']);
                    match name {
                        "radar" => {
                            c.radar_headers += 1;
                            if c.radar_headers == 1 {
                                c.first_radar_line = line;
                            }
                        }
                        "no_fly" => {
                            c.zone_headers += 1;
                            if c.zone_headers == 1 {
                                c.first_zone_line = line;
                            }
                        }
                        "terrain.peak" => {
                            c.peak_headers += 1;
                            if c.peak_headers == 1 {
                                c.first_peak_line = line;
                            }
                        }
                        _ => {}
                    }
                }
                c.values += 1;
                i = end;
                line_start = false;
                continue;
            }
            b'[' | b'{' => {
                depth += 1;
                c.values += 1;
                if ch == b'{' {
                    c.inline_tables += 1;
                }
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            b',' | b'=' | b':' => c.values += 1,
            _ => {}
        }
        line_start = false;
        i += 1;
    }
    c
}

/// Refuses text over [`MAX_SCENARIO_BYTES`] or with more radars, no-fly zones, peaks or values
/// than the limits allow (`extra_values` more, for a JSON definition's heights), before any parser
/// allocates for them; `source` names it in messages.
pub(crate) fn precheck(text: &str, source: &str, extra_values: usize) -> Result<()> {
    if text.len() > MAX_SCENARIO_BYTES {
        return Err(Error::limit(
            source,
            "",
            format!(
                "the text is {} bytes; scenarios of at most {} MiB ({MAX_SCENARIO_BYTES} bytes) \
                 are read",
                text.len(),
                MAX_SCENARIO_BYTES >> 20
            ),
        ));
    }
    let c = scan(text);
    let at = |field: &str, line: usize, message: String| Error::Limit {
        location: Location {
            source: source.to_string(),
            field: field.to_string(),
            line: Some(line),
        },
        message,
    };
    if c.radar_headers > MAX_RADARS {
        return Err(at(
            "radar",
            c.first_radar_line,
            format!(
                "at most {MAX_RADARS} radars are supported, got {}",
                c.radar_headers
            ),
        ));
    }
    if c.zone_headers > MAX_NO_FLY_ZONES {
        return Err(at(
            "no_fly",
            c.first_zone_line,
            format!(
                "at most {MAX_NO_FLY_ZONES} no-fly zones are supported, got {}",
                c.zone_headers
            ),
        ));
    }
    if c.peak_headers > MAX_PEAKS {
        return Err(at(
            "terrain.peak",
            c.first_peak_line,
            format!(
                "at most {MAX_PEAKS} peaks are supported, got {}",
                c.peak_headers
            ),
        ));
    }
    // a radar, zone or peak written inline is one `{`; map, uav, threat, terrain and a JSON
    // document five more
    if c.inline_tables > MAX_RADARS + MAX_NO_FLY_ZONES + MAX_PEAKS + 5 {
        return Err(Error::limit(
            source,
            "",
            format!(
                "the text holds {} tables `{{ ... }}`; a scenario has at most {MAX_RADARS} radars, \
                 {MAX_NO_FLY_ZONES} no-fly zones and {MAX_PEAKS} peaks",
                c.inline_tables
            ),
        ));
    }
    if c.values > MAX_SCENARIO_VALUES + extra_values {
        return Err(Error::limit(
            source,
            "",
            format!(
                "the text holds more than {MAX_SCENARIO_VALUES} values; a scenario has at most \
                 {MAX_RADARS} radars, {MAX_NO_FLY_ZONES} no-fly zones and {MAX_TOTAL_VERTICES} \
                 vertices in all"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scan_counts_headers_and_tables_but_not_strings_or_comments() {
        let text = "name = \"[[radar]] {\"\n# [[radar]]\n[[radar]]\ncenter = [0, 0]\n\
                    [[ \"radar\" ]] # again\n[[no_fly]]\npolygon = [\n[0, 0],\n[1, 0], [0, 1]]\n\
                    description = '''\n[[radar]]\n'''\n[uav]\n";
        let c = scan(text);
        assert_eq!((c.radar_headers, c.first_radar_line), (2, 3));
        assert_eq!((c.zone_headers, c.first_zone_line), (1, 6));
        assert_eq!(c.inline_tables, 0);
        // name, center, [0, 0] and its comma, 2 + 1 + 1 headers, polygon, 4 arrays, 5 commas,
        // description and [uav]
        assert_eq!(c.values, 1 + 1 + 2 + 3 + 1 + 4 + 5 + 1 + 1);
    }
}
