//! The library's modules import each other without circles, and the crate root stays small.
//!
//! Reads every file under `src/`, takes each `crate::…` and `super::…` path outside comments
//! and `#[cfg(test)]` code, resolves it to the deepest module file it names, and asserts the
//! graph of those edges is acyclic. Edges between a module and its own ancestors or
//! descendants (a `mod.rs` re-exporting its children, a child naming its parent's items) are
//! the module tree itself and are not counted. Run alone with
//! `cargo test --test module_graph`.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

type Module = Vec<String>;

fn module_of(relative: &Path) -> Module {
    let mut parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let file = parts.pop().expect("a file name");
    let stem = file.trim_end_matches(".rs");
    if !(stem == "mod" || (parts.is_empty() && stem == "lib")) {
        parts.push(stem.to_owned());
    }
    parts
}

fn collect(dir: &Path, root: &Path, out: &mut BTreeMap<Module, String>) {
    for entry in fs::read_dir(dir).expect("readable src/") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            collect(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let relative = path.strip_prefix(root).expect("under src/");
            let text = fs::read_to_string(&path).expect("a readable source file");
            out.insert(module_of(relative), text);
        }
    }
}

/// The modules `text` (the source of `module`) names through `crate::` and `super::` paths.
fn references(module: &Module, text: &str, modules: &BTreeSet<Module>) -> BTreeSet<Module> {
    let mut found = BTreeSet::new();
    for line in text.lines() {
        let line = line.trim_start();
        if line.starts_with("#[cfg(test)]") {
            break; // the unit tests at the end of a file
        }
        if line.starts_with("//") {
            continue;
        }
        for (keyword, base) in [("crate::", Vec::new()), ("super::", parent(module))] {
            let mut rest = line;
            while let Some(at) = rest.find(keyword) {
                let preceded = rest[..at].chars().next_back();
                rest = &rest[at + keyword.len()..];
                if preceded.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                    continue;
                }
                let mut path = base.clone();
                let mut tail = rest;
                loop {
                    let end = tail
                        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                        .unwrap_or(tail.len());
                    if end == 0 {
                        break;
                    }
                    path.push(tail[..end].to_owned());
                    tail = &tail[end..];
                    match tail.strip_prefix("::") {
                        Some(next) => tail = next,
                        None => break,
                    }
                }
                // `use crate::a::{b, c}`: each name in the group may be a module.
                let mut candidates = vec![path.clone()];
                if let Some(group) = tail.strip_prefix('{') {
                    let group = &group[..group.find('}').unwrap_or(group.len())];
                    for name in group.split(',') {
                        let name = name.trim().split("::").next().unwrap_or("").trim();
                        let mut p = path.clone();
                        p.push(name.to_owned());
                        candidates.push(p);
                    }
                }
                for mut p in candidates {
                    while !p.is_empty() && !modules.contains(&p) {
                        p.pop();
                    }
                    found.insert(p);
                }
            }
        }
    }
    found
}

/// The module `super` names in `module`'s file (for `a/mod.rs` and `a.rs` alike the
/// module is `a`, and `super` is its parent).
fn parent(module: &Module) -> Module {
    let mut p = module.clone();
    p.pop();
    p
}

fn related(a: &Module, b: &Module) -> bool {
    a.starts_with(b) || b.starts_with(a)
}

fn name(m: &Module) -> String {
    if m.is_empty() {
        "crate".to_owned()
    } else {
        m.join("::")
    }
}

/// The modules under `root` (a crate's `src/`), their import edges, and the circles among
/// them.
#[allow(clippy::type_complexity)]
fn import_graph(
    root: &Path,
) -> (
    BTreeSet<Module>,
    BTreeMap<Module, BTreeSet<Module>>,
    Vec<String>,
) {
    let mut sources = BTreeMap::new();
    collect(root, root, &mut sources);
    let modules: BTreeSet<Module> = sources.keys().cloned().collect();
    let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (module, text) in &sources {
        let targets = references(module, text, &modules)
            .into_iter()
            .filter(|t| !related(module, t))
            .collect();
        edges.insert(module.clone(), targets);
    }
    // Depth-first search; a grey node reached again closes a circle.
    #[derive(Clone, Copy, PartialEq)]
    enum State {
        White,
        Grey,
        Black,
    }
    fn visit(
        m: &Module,
        edges: &BTreeMap<Module, BTreeSet<Module>>,
        state: &mut BTreeMap<Module, State>,
        stack: &mut Vec<Module>,
        circles: &mut Vec<String>,
    ) {
        state.insert(m.clone(), State::Grey);
        stack.push(m.clone());
        for t in edges.get(m).into_iter().flatten() {
            match state.get(t).copied().unwrap_or(State::White) {
                State::White => visit(t, edges, state, stack, circles),
                State::Grey => {
                    let start = stack.iter().position(|s| s == t).expect("on the stack");
                    let mut names: Vec<String> = stack[start..].iter().map(name).collect();
                    names.push(name(t));
                    circles.push(names.join(" → "));
                }
                State::Black => {}
            }
        }
        stack.pop();
        state.insert(m.clone(), State::Black);
    }
    let mut state = BTreeMap::new();
    let mut circles = Vec::new();
    for m in &modules {
        if state.get(m).copied().unwrap_or(State::White) == State::White {
            visit(m, &edges, &mut state, &mut Vec::new(), &mut circles);
        }
    }
    (modules, edges, circles)
}

#[test]
fn library_modules_have_no_import_circles() {
    // `MODULE_GRAPH_SRC=/other/src` checks another tree (e.g. an older commit's).
    let root = std::env::var_os("MODULE_GRAPH_SRC").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        Into::into,
    );
    let (modules, edges, circles) = import_graph(&root);
    assert!(
        circles.is_empty(),
        "import circles in src/:\n{}",
        circles.join("\n")
    );
    // The check sees the modules it should.
    assert!(modules.contains(&vec!["sampler".to_owned(), "hessian".to_owned()]));
    assert!(edges[&vec!["cache".to_owned()]].contains(&vec!["config".to_owned()]));
}

/// The example tracer's crate (`examples/tracer/src`) has no import circle either.
#[test]
fn tracer_modules_have_no_import_circles() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tracer/src");
    let (modules, edges, circles) = import_graph(&root);
    assert!(
        circles.is_empty(),
        "import circles in examples/tracer/src/:\n{}",
        circles.join("\n")
    );
    // The check sees the modules it should.
    let module = |path: &str| path.split("::").map(str::to_owned).collect::<Module>();
    assert!(modules.contains(&module("integrator::record")));
    assert!(edges[&module("render::tiles")].contains(&module("integrator")));
}

/// The parser finds a circle when there is one.
#[test]
fn a_circle_is_found() {
    let modules: BTreeSet<Module> = [vec!["a".to_owned()], vec!["b".to_owned()]].into();
    let a = references(&vec!["a".to_owned()], "use crate::b::Thing;", &modules);
    let b = references(&vec!["b".to_owned()], "    use super::a::{X, Y};", &modules);
    assert!(a.contains(&vec!["b".to_owned()]));
    assert!(b.contains(&vec!["a".to_owned()]));
    let none = references(&vec!["a".to_owned()], "/// [`crate::b`]", &modules);
    assert!(none.is_empty());
}

/// The crate root exports at most 25 names (besides `glam` and the public modules): the
/// surface a tracer needs. Everything else lives in a module.
#[test]
fn the_crate_root_exports_at_most_25_names() {
    let lib = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs"))
        .expect("src/lib.rs");
    let mut names = BTreeSet::new();
    let mut in_use = false;
    for line in lib.lines() {
        // Top-level re-exports only (not those inside a module body such as `__bench`).
        if line.starts_with("pub use ") {
            in_use = true;
        }
        if in_use {
            let code = line.trim_start_matches("pub use ");
            for word in code.split(|c: char| !(c.is_alphanumeric() || c == '_')) {
                if word.starts_with(|c: char| c.is_ascii_uppercase()) {
                    names.insert(word.to_owned());
                }
            }
        }
        if line.ends_with(';') {
            in_use = false;
        }
    }
    assert!(
        names.len() <= 25,
        "{} names at the crate root: {names:?}",
        names.len()
    );
    assert!(names.contains("IrradianceCache") && names.contains("StratifiedSampler"));
}

/// The crate's mechanics sit behind at most one hidden module, `__bench`, and only the
/// benches reach it: tests and examples compile against the crate as users get it (there is
/// no `internals` feature to open a back door).
#[test]
fn only_the_benches_reach_the_hidden_module() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = fs::read_to_string(root.join("src/lib.rs")).expect("src/lib.rs");
    let hidden = lib.matches("#[doc(hidden)]\npub mod ").count();
    assert!(hidden <= 1, "{hidden} hidden modules in src/lib.rs");
    let manifest = fs::read_to_string(root.join("Cargo.toml")).expect("Cargo.toml");
    assert!(
        !manifest.contains("internals"),
        "an `internals` feature in Cargo.toml"
    );
    let mut files = Vec::new();
    let mut stack = vec![root.join("tests"), root.join("examples")];
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).expect("a directory").flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    assert!(files.len() > 10, "{} files", files.len());
    let this = root.join("tests/module_graph.rs");
    for file in files.into_iter().filter(|f| *f != this) {
        let text = fs::read_to_string(&file).expect("readable");
        assert!(
            !crate_path_segments(&text).contains("__bench"),
            "{} uses the hidden module",
            file.display()
        );
    }
}

/// The path segments of every `use irradiance_cache…;` statement and every
/// `irradiance_cache::…` path in `text`.
fn crate_path_segments(text: &str) -> BTreeSet<String> {
    let mut segments = BTreeSet::new();
    let mut rest = text;
    while let Some(at) = rest.find("irradiance_cache::") {
        let tail = &rest[at + "irradiance_cache::".len()..];
        // A path runs until the end of its statement or expression: `;`, or a `(`/space
        // outside braces.
        let mut depth = 0_i32;
        let end = tail
            .char_indices()
            .find(|&(_, c)| {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                c == ';' || (depth <= 0 && (c == '(' || c == ')' || c == '\n' || c == '<'))
            })
            .map_or(tail.len(), |(i, _)| i);
        for word in tail[..end].split(|c: char| !(c.is_alphanumeric() || c == '_')) {
            if !word.is_empty() {
                segments.insert(word.to_owned());
            }
        }
        rest = &tail[end..];
    }
    segments
}

#[test]
fn hidden_paths_are_found_in_any_import_form() {
    for text in [
        "use irradiance_cache::__bench::RecordStore;",
        "use irradiance_cache::{\n    CacheMode, __bench::BruteForce,\n};",
        "let x = irradiance_cache::__bench::record_id(3);",
    ] {
        assert!(crate_path_segments(text).contains("__bench"), "{text}");
    }
    let public = crate_path_segments("use irradiance_cache::sampler::{Pcg32, mix64};");
    assert!(!public.contains("__bench"), "{public:?}");
}
