//! The core's modules are laid in layers, each importing only from the layers below it, so that
//! no import circle can form: a new module, or an import from above, fails here until the table
//! says where it belongs.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Each unit of the core and its layer, bottom first. A unit is a top-level module with its
/// sub-modules (`scenario` holds `scenario/*.rs`), or a sub-module listed on its own; the
/// planners (`planner/**`) are one layer whose inner order is theirs (no circle among them:
/// `no_two_modules_import_each_other_through_any_path`), above the trajectory planner they end
/// with.
const LAYERS: &[(&str, u32)] = &[
    ("error", 0),
    ("geom", 0),
    // polygon rings as OGC simple features: exact orientation, crossings, holes
    ("ring", 1),
    // the generic A* and its open list, which import nothing of the core
    ("search", 0),
    // the iteration loop and its observers, which see routes as points; the thread team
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
    // the fleet's checker: separation and arrivals read off timed routes, apart from the planners
    ("fleet/check", 4),
    // the motion validator the planners share (the checker `path` keeps its own)
    ("clearance", 4),
    // the state spaces
    ("motion", 5),
    // the lattice's distances to the target
    ("distance_field", 6),
    ("world", 7),
    ("continuous", 8),
    // the 3D lattice over terrain and its checker
    ("space3d", 8),
    ("planner", 9),
    ("generate", 10),
    // flying a plan: the world, its updates and the planners below it
    ("flight", 10),
    // a fleet: members, time along their routes, the space-time search and the fleet planners
    ("fleet", 11),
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

/// The module a file under `src` is (`planner/aco/mod.rs` and `planner/aco.rs` are both
/// `planner::aco`; `lib.rs` is the crate, the empty path).
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| {
            c.as_os_str()
                .to_string_lossy()
                .trim_end_matches(".rs")
                .to_string()
        })
        .collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

/// The code of a file without what cannot import: its inline test module (test code may use
/// any layer, in the file or in a `tests.rs` of its own), comments, string and char literals.
fn code_of(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests {").next().unwrap();
    let chars: Vec<char> = text.chars().collect();
    let at = |i: usize, s: &str| {
        s.chars()
            .enumerate()
            .all(|(k, c)| chars.get(i + k) == Some(&c))
    };
    let find = |from: usize, s: &str| (from..chars.len()).find(|&i| at(i, s));
    let word = |c: char| c.is_alphanumeric() || c == '_';
    let mut out = String::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if at(i, "//") {
            i = find(i, "\n").unwrap_or(chars.len());
        } else if at(i, "/*") {
            i = find(i + 2, "*/").map_or(chars.len(), |j| j + 2);
        } else if c == 'r' && (i == 0 || !word(chars[i - 1])) && {
            let hashes = chars[i + 1..].iter().take_while(|&&h| h == '#').count();
            chars.get(i + 1 + hashes) == Some(&'"')
        } {
            // a raw string: r"..." or r#"..."#
            let hashes = chars[i + 1..].iter().take_while(|&&h| h == '#').count();
            let close: String = std::iter::once('"')
                .chain("#".repeat(hashes).chars())
                .collect();
            i = find(i + 2 + hashes, &close).map_or(chars.len(), |j| j + close.len());
            out.push_str("\"\"");
        } else if c == '"' {
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                i += if chars[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == '\'' && (at(i + 2, "'") || (chars.get(i + 1) == Some(&'\\'))) {
            // a char literal ('x', '\n', '\u{..}'), not a lifetime ('a)
            i = find(i + 2, "'").map_or(chars.len(), |j| j + 1);
            out.push_str("' '");
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// The paths that start at `crate::`, `super::` or `self::` in `code`, each `use` tree's groups
/// spread out (`use super::{a, b::c}` gives `super::a` and `super::b::c`).
fn paths(code: &str) -> Vec<Vec<String>> {
    let chars: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    for i in 0..chars.len() {
        let boundary = i == 0 || !(chars[i - 1].is_alphanumeric() || "_:".contains(chars[i - 1]));
        let starts = ["crate::", "super::", "self::"].iter().any(|s| {
            s.chars()
                .enumerate()
                .all(|(k, c)| chars.get(i + k) == Some(&c))
        });
        if boundary && starts {
            tree(&chars, &mut { i }, Vec::new(), &mut out);
        }
    }
    out
}

/// Reads one use tree at `chars[*i]` below `prefix`, pushing each path it names to `out`.
fn tree(chars: &[char], i: &mut usize, mut prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
    let skip = |i: &mut usize| {
        while *i < chars.len() && chars[*i].is_whitespace() {
            *i += 1;
        }
    };
    loop {
        skip(i);
        if chars.get(*i) == Some(&'{') {
            *i += 1;
            loop {
                skip(i);
                match chars.get(*i) {
                    None => return,
                    Some('}') => {
                        *i += 1;
                        return;
                    }
                    Some(',') => *i += 1,
                    Some(_) => tree(chars, i, prefix.clone(), out),
                }
            }
        }
        let start = *i;
        while *i < chars.len() && (chars[*i].is_alphanumeric() || chars[*i] == '_') {
            *i += 1;
        }
        let segment: String = chars[start..*i].iter().collect();
        if segment.is_empty() {
            break;
        }
        prefix.push(segment);
        skip(i);
        if chars.get(*i) == Some(&':') && chars.get(*i + 1) == Some(&':') {
            *i += 2;
        } else {
            break;
        }
    }
    if !prefix.is_empty() {
        out.push(prefix);
    }
}

/// The module that `path`, written in module `me`, names: its longest prefix that is a module
/// of the crate (`crate::planner::aco::AcoParams` is `planner::aco`; `super::x` from
/// `planner::aco` is `planner::x`).
fn resolve(me: &[String], path: &[String], modules: &BTreeSet<Vec<String>>) -> Vec<String> {
    let mut at: Vec<String> = me.to_vec();
    let mut rest = path;
    if rest.first().is_some_and(|s| s == "crate") {
        at.clear();
        rest = &rest[1..];
    }
    while let Some(first) = rest.first() {
        match first.as_str() {
            "super" => {
                at.pop();
            }
            "self" => {}
            _ => break,
        }
        rest = &rest[1..];
    }
    at.extend(rest.iter().cloned());
    while !at.is_empty() && !modules.contains(&at) {
        at.pop();
    }
    at
}

/// The re-exports of lib.rs, named by the module that defines them.
fn reexported(module: &[String], path: &[String]) -> Option<&'static str> {
    if !module.is_empty() {
        return None;
    }
    let first = path.iter().find(|s| *s != "crate" && *s != "self")?;
    match first.as_str() {
        "Scenario" => Some("scenario"),
        "World" => Some("world"),
        "Error" | "Result" => Some("error"),
        _ => None,
    }
}

/// The modules that the code of module `me` (its text `text`) imports.
fn imports(me: &[String], text: &str, modules: &BTreeSet<Vec<String>>) -> Vec<Vec<String>> {
    paths(&code_of(text))
        .iter()
        .map(|p| {
            let named = resolve(me, p, modules);
            match reexported(&named, p) {
                Some(m) => vec![m.to_string()],
                None => named,
            }
        })
        .filter(|m| !m.is_empty())
        .collect()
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

/// The crate's code files under `src` (test files left out), each with its module, and the set
/// of all its modules.
struct Crate {
    files: Vec<(PathBuf, Vec<String>, String)>,
    modules: BTreeSet<Vec<String>>,
}

fn the_crate() -> Crate {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut found = Vec::new();
    sources(&src, &mut found);
    found.sort();
    let mut files = Vec::new();
    let mut modules = BTreeSet::new();
    for file in found {
        let rel = file.strip_prefix(&src).unwrap().to_path_buf();
        let module = module_of(&rel);
        modules.insert(module.clone());
        if !is_test_file(&src, &rel) {
            let text = std::fs::read_to_string(&file).unwrap();
            files.push((rel, module, text));
        }
    }
    Crate { files, modules }
}

/// The first circle in `edges` (a module that, through the modules it imports, imports
/// itself), as the modules along it, or None.
fn circle(edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    fn visit(
        at: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        done: &mut BTreeSet<Vec<String>>,
        path: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        if let Some(k) = path.iter().position(|p| p == at) {
            let mut found = path[k..].to_vec();
            found.push(at.clone());
            return Some(found);
        }
        if done.contains(at) {
            return None;
        }
        path.push(at.clone());
        for next in edges.get(at).into_iter().flatten() {
            if let Some(found) = visit(next, edges, done, path) {
                return Some(found);
            }
        }
        path.pop();
        done.insert(at.clone());
        None
    }
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|start| visit(start, edges, &mut done, &mut Vec::new()))
}

/// The import graph between the modules two levels down (`planner::aco`, `flight::replan`;
/// the files of one such module, `planner/aco/*.rs`, are its own), without the imports between
/// a module and those it contains (a parent declares its children; a child uses its parent's
/// shared items).
fn module_graph(krate: &Crate) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (_, module, text) in &krate.files {
        let from: Vec<String> = module.iter().take(2).cloned().collect();
        for used in imports(module, text, &krate.modules) {
            let to: Vec<String> = used.into_iter().take(2).collect();
            let nested = from.starts_with(&to) || to.starts_with(&from);
            if !nested {
                edges.entry(from.clone()).or_default().insert(to);
            }
        }
    }
    edges
}

#[test]
fn every_module_imports_only_from_below() {
    let krate = the_crate();
    let layer: BTreeMap<&str, u32> = LAYERS.iter().copied().collect();
    let mut broken = Vec::new();
    for (rel, module, text) in &krate.files {
        if module.is_empty() {
            continue; // lib.rs declares every module
        }
        let unit = unit(module);
        let Some(&own) = layer.get(unit.as_str()) else {
            broken.push(format!(
                "{}: the unit `{unit}` has no layer in tests/layers.rs",
                rel.display()
            ));
            continue;
        };
        for used in imports(module, text, &krate.modules) {
            let used = self::unit(&used);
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
fn no_two_modules_import_each_other_through_any_path() {
    let krate = the_crate();
    let graph = module_graph(&krate);
    assert!(
        graph.values().map(BTreeSet::len).sum::<usize>() > 100,
        "the graph was not read"
    );
    if let Some(found) = circle(&graph) {
        let names: Vec<String> = found.iter().map(|m| m.join("::")).collect();
        panic!("an import circle: {}", names.join(" -> "));
    }
}

#[test]
fn the_check_reads_every_path_form_and_skips_what_cannot_import() {
    let modules: BTreeSet<Vec<String>> = [
        "geom",
        "motion",
        "world",
        "planner",
        "planner/search",
        "planner/aco",
        "planner/aco/walk",
        "planner/lattice",
        "generate",
        "flight",
        "scenario",
    ]
    .iter()
    .map(|m| m.split('/').map(String::from).collect())
    .collect();
    let me: Vec<String> = ["planner", "aco", "walk"].map(String::from).to_vec();
    let text = "use crate::geom::Point;\nuse crate::{motion::Lattice, world::{self, X}};\n\
                // crate::flight\n/* crate::flight */ let s = \"crate::flight\"; let c = '\"';\n\
                fn f() -> crate::World { super::super::search::astar() }\n\
                use super::super::lattice;\nuse self::inner::Y;\n\
                #[cfg(test)]\nmod tests {\n use crate::generate;\n}\n";
    let got: Vec<String> = imports(&me, text, &modules)
        .iter()
        .map(|m| m.join("/"))
        .collect();
    assert_eq!(
        got,
        [
            "geom",
            "motion",
            "world",
            "world",
            "world",
            "planner/search",
            "planner/lattice",
            "planner/aco/walk"
        ]
    );
    assert_eq!(
        module_of(Path::new("planner/aco/mod.rs")),
        ["planner", "aco"]
    );
    assert_eq!(
        unit(&module_of(Path::new("planner/aco/walk.rs"))),
        "planner"
    );
    assert_eq!(
        unit(&module_of(Path::new("scenario/headings.rs"))),
        "scenario"
    );
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    // declared `#[cfg(test)] mod tests;` in scenario.rs and motion/mod.rs: test code
    assert!(is_test_file(&src, Path::new("scenario/tests.rs")));
    assert!(is_test_file(&src, Path::new("motion/tests.rs")));
    // no such declaration beside it: checked as code
    assert!(!is_test_file(&src, Path::new("planner/tests.rs")));
    assert!(!is_test_file(&src, Path::new("motion/lattice.rs")));
}

#[test]
fn the_check_finds_a_circle_of_three_and_none_in_a_chain() {
    let m = |s: &str| vec![s.to_string()];
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    edges.entry(m("a")).or_default().insert(m("b"));
    edges.entry(m("b")).or_default().insert(m("c"));
    assert_eq!(circle(&edges), None);
    edges.entry(m("c")).or_default().insert(m("a"));
    assert_eq!(circle(&edges), Some(vec![m("a"), m("b"), m("c"), m("a")]));
}
