//! The layers of docs/architecture.md, read from the sources: a module of `src/` names only the
//! modules of the layers below it (`crate::…` outside comments and unit tests), so an import that
//! runs back up — a core that knows a scene, a lesson file that builds runs — fails here.

use std::collections::BTreeSet;
use std::path::Path;

/// Each top-level module and the modules it may use; the lists form a DAG, so keeping to them
/// also keeps the graph without a cycle.
const ALLOWED: &[(&str, &[&str])] = &[
    ("core", &[]),
    ("units", &["core"]),
    ("scene", &["core", "units"]),
    ("lesson", &["core", "scene", "units"]),
    ("run", &["core", "scene", "units"]),
    ("export", &["core", "run", "scene", "units"]),
    ("palette", &["core"]),
    ("watch", &[]),
    ("simulation", &["core", "lesson", "run", "scene", "units"]),
    ("stability", &["core", "lesson", "run", "scene", "units"]),
    (
        "resonance",
        &["core", "lesson", "run", "scene", "stability", "units"],
    ),
    (
        "expect",
        &[
            "core",
            "lesson",
            "resonance",
            "run",
            "scene",
            "stability",
            "units",
        ],
    ),
    (
        "extent",
        &["core", "lesson", "run", "scene", "simulation", "units"],
    ),
    ("bench", &["core", "run", "scene", "stability", "units"]),
    (
        "report",
        &[
            "core",
            "lesson",
            "palette",
            "resonance",
            "run",
            "scene",
            "stability",
            "units",
        ],
    ),
    (
        "tui",
        &[
            "core",
            "extent",
            "lesson",
            "palette",
            "report",
            "run",
            "scene",
            "simulation",
            "stability",
            "units",
            "watch",
        ],
    ),
    (
        "cli",
        &[
            "bench",
            "core",
            "expect",
            "export",
            "extent",
            "lesson",
            "palette",
            "report",
            "resonance",
            "run",
            "scene",
            "simulation",
            "stability",
            "tui",
            "units",
            "watch",
        ],
    ),
];

/// The top-level modules the code of `text` names, comments and unit tests left out.
fn used(text: &str) -> BTreeSet<String> {
    let code = text
        .split("\n#[cfg(test)]\nmod tests")
        .next()
        .unwrap_or(text);
    let mut names = BTreeSet::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        for (at, _) in line.match_indices("crate::") {
            let name: String = line[at + 7..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                .collect();
            // The exported macro stands at the crate's root but is the scene's.
            names.insert(if name == "with_dimension" {
                "scene".into()
            } else {
                name
            });
        }
        if line.contains("with_dimension!") {
            names.insert("scene".into());
        }
    }
    names
}

fn sources(dir: &Path, found: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, found);
        } else if path.extension().is_some_and(|e| e == "rs") {
            found.push(path);
        }
    }
}

#[test]
fn every_module_uses_only_the_layers_below_it() {
    let src = Path::new("src");
    let mut files = Vec::new();
    sources(src, &mut files);
    let mut checked = BTreeSet::new();
    for file in files {
        let relative = file.strip_prefix(src).unwrap();
        let top = relative.components().next().unwrap().as_os_str();
        let top = top.to_str().unwrap().trim_end_matches(".rs");
        if matches!(top, "lib" | "main") || relative.ends_with("tests.rs") {
            continue;
        }
        let Some((_, allowed)) = ALLOWED.iter().find(|(name, _)| *name == top) else {
            panic!("{top} (in {}) has no place in the layers", file.display());
        };
        let text = std::fs::read_to_string(&file).unwrap();
        for name in used(&text) {
            assert!(
                name == top || allowed.contains(&name.as_str()),
                "{} uses crate::{name}, above its layer",
                file.display()
            );
        }
        checked.insert(top.to_owned());
    }
    // Every layer named exists, so the table cannot silently go stale.
    let named: BTreeSet<String> = ALLOWED.iter().map(|(n, _)| n.to_string()).collect();
    assert_eq!(checked, named);
}

#[test]
fn the_reader_sees_imports_and_skips_comments_and_unit_tests() {
    let text = "use crate::core::State; // crate::tui\nfn f() { crate::with_dimension!(1, D => ()) }\n\
                #[cfg(test)]\nmod tests {\n    use crate::cli;\n}\n";
    let found: Vec<String> = used(text).into_iter().collect();
    assert_eq!(found, ["core", "scene"]);
}
