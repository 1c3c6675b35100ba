//! The core's modules are laid in layers, each importing only from the layers below it, so that
//! no import circle can form: a new module, or an import from above, fails here until the table
//! says where it belongs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Each unit of the core and its layer, bottom first. A unit is a top-level module with its
/// sub-modules (`scenario` holds `scenario/*.rs`), or a sub-module listed on its own (the generic
/// A* of `planner/search`, which imports nothing of the core); the planners (`planner/**`) are one
/// layer whose inner order is theirs, above the trajectory planner they end with.
const LAYERS: &[(&str, u32)] = &[
    ("error", 0),
    ("geom", 0),
    // polygon rings as OGC simple features: exact orientation, crossings, holes
    ("ring", 1),
    ("planner/search", 0),
    // the iteration loop and its observers, which see routes as points
    ("executor", 2),
    // data and validation
    ("scenario", 2),
    // the state space seam and the exact search over any state space
    ("space", 2),
    ("presets", 3),
    // threat and geometry over a scenario; the independent checker
    ("threat", 3),
    // the ground under the map and what radars see over it (heights, line of sight, masking)
    ("terrain", 3),
    ("path", 4),
    // the motion validator the planners share (the checker `path` keeps its own)
    ("clearance", 4),
    // the state spaces
    ("motion", 5),
    ("reach", 6),
    ("world", 7),
    ("continuous", 8),
    // the 3D lattice over terrain and its checker
    ("space3d", 8),
    ("planner", 9),
    ("generate", 10),
    // flying a plan: the world, its updates and the planners below it
    ("flight", 10),
];

/// The unit of a module path (`planner/search/x` or `scenario/input`): its first two components
/// when the table lists them, else its first.
fn unit(path: &[String]) -> String {
    if path.len() > 1 {
        let two = format!("{}/{}", path[0], path[1]);
        if LAYERS.iter().any(|&(u, _)| u == two) {
            return two;
        }
    }
    path[0].clone()
}

/// The unit a file under `src` belongs to.
fn unit_of(rel: &Path) -> String {
    let parts: Vec<String> = rel
        .components()
        .map(|c| {
            let c = c.as_os_str().to_string_lossy();
            c.trim_end_matches(".rs").to_string()
        })
        .collect();
    unit(&parts)
}

/// The units named by `crate::` paths in the code of `text` outside its test module (test code
/// may use any layer, in the file or in a `tests.rs` of its own).
fn imports(text: &str) -> Vec<String> {
    let code = text.split("#[cfg(test)]\nmod tests").next().unwrap();
    let mut out = Vec::new();
    for line in code.lines() {
        let line = line.trim_start();
        if line.starts_with("//") {
            continue;
        }
        let mut rest = line;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            let path: Vec<String> = rest
                .split("::")
                .map(|seg| {
                    seg.chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect::<String>()
                })
                .take_while(|seg| !seg.is_empty())
                .collect();
            // the re-exports of lib.rs
            let named = match path.first().map(String::as_str) {
                Some("Scenario") => "scenario".to_string(),
                Some("World") => "world".to_string(),
                Some("Error" | "Result") => "error".to_string(),
                _ => unit(&path),
            };
            out.push(named);
        }
    }
    out
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// True if `rel` is a module's test file (`motion/tests.rs`): test code, which may use any layer.
/// Only when the module beside it (`motion/mod.rs` or `motion.rs`) declares it test-only, so that
/// no code outside the tests can hide in a file of that name.
fn is_test_file(src: &Path, rel: &Path) -> bool {
    if rel.file_name().is_none_or(|n| n != "tests.rs") {
        return false;
    }
    let folder = src.join(rel.parent().unwrap());
    let declares = |parent: PathBuf| {
        std::fs::read_to_string(parent).is_ok_and(|text| text.contains("#[cfg(test)]\nmod tests;"))
    };
    declares(folder.join("mod.rs")) || declares(folder.with_extension("rs"))
}

#[test]
fn every_module_imports_only_from_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let layer: BTreeMap<&str, u32> = LAYERS.iter().copied().collect();
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    let mut broken = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let unit = unit_of(rel);
        if unit == "lib" || is_test_file(&src, rel) {
            continue;
        }
        let Some(&own) = layer.get(unit.as_str()) else {
            broken.push(format!(
                "{}: the unit `{unit}` has no layer in tests/layers.rs",
                rel.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        for used in imports(&text) {
            if used == unit {
                continue;
            }
            match layer.get(used.as_str()) {
                Some(&l) if l < own => {}
                Some(&l) => broken.push(format!(
                    "{}: `{unit}` (layer {own}) imports `{used}` (layer {l}), not from below",
                    rel.display()
                )),
                None => broken.push(format!(
                    "{}: imports `{used}`, which has no layer in tests/layers.rs",
                    rel.display()
                )),
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}

#[test]
fn the_check_sees_an_import_from_above() {
    let text = "use crate::geom::Point;\nuse crate::motion::Lattice;\n// crate::world\n\
                fn f() -> crate::World { crate::planner::search::astar() }\n\
                use crate::planner::lattice;\n#[cfg(test)]\nmod tests {\n use crate::generate;\n}\n";
    assert_eq!(
        imports(text),
        ["geom", "motion", "world", "planner/search", "planner"]
    );
    assert_eq!(unit_of(Path::new("planner/aco/walk.rs")), "planner");
    assert_eq!(unit_of(Path::new("scenario/headings.rs")), "scenario");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    // declared `#[cfg(test)] mod tests;` in scenario.rs and motion/mod.rs: test code
    assert!(is_test_file(&src, Path::new("scenario/tests.rs")));
    assert!(is_test_file(&src, Path::new("motion/tests.rs")));
    // no such declaration beside it: checked as code
    assert!(!is_test_file(&src, Path::new("planner/tests.rs")));
    assert!(!is_test_file(&src, Path::new("motion/lattice.rs")));
}
