//! The layering rule, checked on the source tree: the command line (`src/cli/`, and
//! `src/main.rs`) sits on top of the library, and nothing underneath uses it; the top-level
//! modules of the library depend on each other without cycles.
//!
//! - No file outside `src/cli/` and `src/main.rs` mentions `crate::cli` or `granchain::cli`,
//!   or uses clap or indicatif (flags and progress bars are the command line's).
//! - The graph of top-level modules, with an edge X -> Y for each `use crate::Y` or
//!   `crate::Y::` in a file of X (comments ignored, macros such as `crate::dispatch!` are not
//!   modules), has no cycle.
//!
//! A failure names the file and line, or the cycle with one line per edge.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Files outside `src/cli/` still allowed to use the command line or clap, while the branches
/// that remove those uses are merged. **The lead empties this list at merge**; a file listed
/// here that no longer needs it makes the test fail, so the list cannot go stale.
const KNOWN_CLI_USERS: &[&str] = &[];

/// Module edges allowed despite closing a cycle, while the branches that remove them are
/// merged. **The lead empties this list at merge** (a listed edge that no longer exists fails
/// the test).
const KNOWN_EDGES: &[(&str, &str)] = &[];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// `src/...` path of a file, with forward slashes.
fn rel(p: &Path) -> String {
    p.strip_prefix(root())
        .unwrap()
        .to_string_lossy()
        .replace('\\', "/")
}

/// The top-level module a file belongs to (`src/study/grid.rs` -> `study`); `None` for the
/// crate root and the binary.
fn top_module(rel: &str) -> Option<String> {
    let rest = rel.strip_prefix("src/")?;
    if rest == "lib.rs" || rest == "main.rs" {
        return None;
    }
    let first = rest.split('/').next()?;
    Some(first.trim_end_matches(".rs").to_string())
}

/// The code of a line: `//` comments (and doc comments) removed, string contents kept.
fn code(line: &str) -> &str {
    let t = line.trim_start();
    if t.starts_with("//") {
        return "";
    }
    let bytes = line.as_bytes();
    let mut in_str = false;
    let mut i = 0;
    while i + 1 < bytes.len() {
        match bytes[i] {
            b'\\' if in_str => i += 1,
            b'"' => in_str = !in_str,
            b'/' if !in_str && bytes[i + 1] == b'/' => return &line[..i],
            _ => {}
        }
        i += 1;
    }
    line
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Whether `word` occurs in `text` as a whole identifier path start (not inside a longer name).
fn has_word(text: &str, word: &str) -> bool {
    text.match_indices(word).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + word.len()..].chars().next();
        !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
    })
}

/// Top-level modules named by `crate::X` paths in one line of code.
fn crate_refs(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        if code[..i].chars().next_back().is_some_and(is_ident) {
            continue; // `granchain_crate::` or similar
        }
        let rest = &code[i + "crate::".len()..];
        if let Some(list) = rest.strip_prefix('{') {
            // use crate::{a, b::c, d as e};
            let inner = list.split('}').next().unwrap_or("");
            for item in inner.split(',') {
                let name: String = item.trim().chars().take_while(|c| is_ident(*c)).collect();
                if !name.is_empty() && name != "self" {
                    out.push(name);
                }
            }
            continue;
        }
        let name: String = rest.chars().take_while(|c| is_ident(*c)).collect();
        let next = rest[name.len()..].chars().next();
        // `crate::name!` is a macro exported at the root, not a module.
        if !name.is_empty() && next != Some('!') && next != Some('(') {
            out.push(name);
        }
    }
    out
}

struct Source {
    rel: String,
    text: String,
}

fn sources() -> Vec<Source> {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    files
        .into_iter()
        .map(|p| Source {
            rel: rel(&p),
            text: std::fs::read_to_string(&p).unwrap(),
        })
        .collect()
}

fn in_cli(rel: &str) -> bool {
    rel.starts_with("src/cli/") || rel == "src/main.rs"
}

/// Uses of the command line or its crates outside it, as `file:line: text`.
fn cli_uses(src: &Source) -> Vec<String> {
    let mut found = Vec::new();
    for (n, line) in src.text.lines().enumerate() {
        let c = code(line);
        // Mentions, even in doc links, are a dependency on the command line.
        let mentions = line.contains("crate::cli") || line.contains("granchain::cli");
        let crates = has_word(c, "clap") || has_word(c, "indicatif");
        if mentions || crates {
            found.push(format!("{}:{}: {}", src.rel, n + 1, line.trim()));
        }
    }
    found
}

#[test]
fn nothing_outside_the_cli_uses_it() {
    let mut bad = Vec::new();
    let mut listed_but_clean = Vec::new();
    for src in sources().iter().filter(|s| !in_cli(&s.rel)) {
        let uses = cli_uses(src);
        if KNOWN_CLI_USERS.contains(&src.rel.as_str()) {
            if uses.is_empty() {
                listed_but_clean.push(src.rel.clone());
            }
        } else {
            bad.extend(uses);
        }
    }
    assert!(
        bad.is_empty(),
        "the library must not use the command line, clap or indicatif (move it to src/cli/):\n{}",
        bad.join("\n")
    );
    assert!(
        listed_but_clean.is_empty(),
        "no longer use the command line: remove from KNOWN_CLI_USERS in tests/cli_layering.rs: {}",
        listed_but_clean.join(", ")
    );
}

/// Edge X -> Y with the first line that makes it.
fn module_graph() -> BTreeMap<String, BTreeMap<String, String>> {
    let mut g: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    let srcs = sources();
    let modules: BTreeSet<String> = srcs.iter().filter_map(|s| top_module(&s.rel)).collect();
    for src in &srcs {
        let Some(from) = top_module(&src.rel) else {
            continue;
        };
        let known_cli_user = KNOWN_CLI_USERS.contains(&src.rel.as_str());
        let edges = g.entry(from.clone()).or_default();
        for (n, line) in src.text.lines().enumerate() {
            for to in crate_refs(code(line)) {
                if to == from || !modules.contains(&to) {
                    continue;
                }
                // Listed command-line users are reported by the other test.
                if known_cli_user && to == "cli" {
                    continue;
                }
                edges
                    .entry(to)
                    .or_insert_with(|| format!("{}:{}: {}", src.rel, n + 1, line.trim()));
            }
        }
    }
    g
}

/// A cycle of the graph, as its nodes in order, if there is one.
fn find_cycle(g: &BTreeMap<String, BTreeMap<String, String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeMap<String, String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in g
            .get(n)
            .map(|e| e.keys().cloned().collect::<Vec<_>>())
            .unwrap_or_default()
        {
            match state.get(&m).copied().unwrap_or(0) {
                1 => {
                    let start = stack.iter().position(|x| *x == m).unwrap();
                    let mut c = stack[start..].to_vec();
                    c.push(m);
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(&m, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if state.get(n).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, g, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn top_level_modules_have_no_cycle() {
    let mut g = module_graph();
    let mut stale = Vec::new();
    for (from, to) in KNOWN_EDGES {
        match g.get_mut(*from).and_then(|e| e.remove(*to)) {
            Some(_) => {}
            None => stale.push(format!("{from} -> {to}")),
        }
    }
    if let Some(c) = find_cycle(&g) {
        let lines: Vec<String> = c
            .windows(2)
            .map(|w| format!("  {} -> {}: {}", w[0], w[1], g[&w[0]][&w[1]]))
            .collect();
        panic!(
            "the top-level modules depend on each other in a cycle ({}); move the shared piece \
             down to a lower module:\n{}",
            c.join(" -> "),
            lines.join("\n")
        );
    }
    assert!(
        stale.is_empty(),
        "no longer exist: remove from KNOWN_EDGES in tests/cli_layering.rs: {}",
        stale.join(", ")
    );
}

#[test]
fn the_checks_see_what_they_should() {
    // The scanners themselves: a use in code counts, a mention in a plain comment does not.
    assert_eq!(
        crate_refs("use crate::{config::Config, run, self};"),
        ["config", "run"]
    );
    assert_eq!(
        crate_refs("crate::dispatch!(level, f())"),
        Vec::<String>::new()
    );
    assert_eq!(
        crate_refs("let x = crate::stability::omega_max(c, v);"),
        ["stability"]
    );
    assert_eq!(code("let a = 1; // uses crate::cli"), "let a = 1; ");
    assert_eq!(code("let s = \"http://x\"; // c"), "let s = \"http://x\"; ");
    assert!(has_word("use clap::Args;", "clap"));
    assert!(!has_word("let clapper = 1;", "clap"));
    let mut g = BTreeMap::new();
    g.insert(
        "a".to_string(),
        BTreeMap::from([("b".to_string(), "x".to_string())]),
    );
    g.insert(
        "b".to_string(),
        BTreeMap::from([("a".to_string(), "y".to_string())]),
    );
    assert_eq!(find_cycle(&g).unwrap(), ["a", "b", "a"]);
}
