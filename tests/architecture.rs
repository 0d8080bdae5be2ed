//! The boundaries of ARCHITECTURE.md, checked where a tool can check them. The tables are read
//! from ARCHITECTURE.md itself, so the document and this test cannot drift apart:
//!
//! - the crate layering: `cargo metadata` gives every workspace crate's dependencies, and each
//!   must be allowed by its row of the table (the rows are in layer order: a crate may only
//!   name crates above it);
//! - no `unsafe` and no FFI (`extern`, the FMI layers' C side) in the sources of the crates
//!   whose row says so (the models, `ode`, the description, the root crate's `src/`);
//! - the root crate's folders: which module of `src/` may use which;
//! - no module circle in any target of any workspace crate.
//!
//! The module graph comes from a light text parser, not from rustc: it strips comments and
//! string literals, follows `mod` declarations (`#[path]` included) to their files, and reads
//! `use` trees and `crate::`/`super::`/`self::` paths (and paths through a child module or a
//! name a `use` brought in). A path is resolved through the `use` bindings, re-exports and glob
//! re-exports of the modules it passes, to the module that defines the item. A `pub use` is a
//! re-export, not a dependency of the module that writes it; paths written in a macro's body
//! with `$crate` are the expansion site's and are left out. Good enough to find a circle between
//! files, which is what it is for; it does not type-check.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The module dependencies that close the circles that exist today, by crate: (from, to), "" for
/// the crate root. Issue 21 asks for no circle; until they are gone these edges are listed here,
/// so that any NEW circle fails the test, and so does a listed edge that no longer closes a
/// circle (remove it then: this list only shrinks).
const KNOWN_BACK_EDGES: &[(&str, &str, &str)] = &[];

/// `unsafe` that exists today in a crate whose row says "no", by file and line (trimmed): none.
/// Listed here it would be an exception the test tolerates; the list only shrinks, and a listed
/// line that has gone fails the test too.
const KNOWN_UNSAFE: &[(&str, &str)] = &[];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

// ---------------------------------------------------------------------------------------------
// The tables of ARCHITECTURE.md

/// The rows (cells, header and separator left out) of the markdown table that follows the
/// comment `<!-- checked: NAME -->` in ARCHITECTURE.md.
fn doc_table(name: &str) -> Vec<Vec<String>> {
    let path = root().join("ARCHITECTURE.md");
    let doc = std::fs::read_to_string(&path).expect("ARCHITECTURE.md at the root");
    let marker = format!("<!-- checked: {name} -->");
    let start = doc
        .find(&marker)
        .unwrap_or_else(|| panic!("ARCHITECTURE.md has no `{marker}`"));
    let rows: Vec<Vec<String>> = doc[start + marker.len()..]
        .lines()
        .skip_while(|l| l.trim().is_empty())
        .take_while(|l| l.trim_start().starts_with('|'))
        .skip(2)
        .map(|l| {
            let l = l.trim().trim_start_matches('|').trim_end_matches('|');
            l.split('|').map(|c| c.trim().to_string()).collect()
        })
        .collect();
    assert!(!rows.is_empty(), "the table after `{marker}` is empty");
    rows
}

/// The names in backticks of a cell (`-` or prose around them is ignored).
fn ticked(cell: &str) -> Vec<String> {
    cell.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

struct CrateRow {
    name: String,
    folder: String,
    may: Vec<String>,
    dev: Vec<String>,
    unsafe_allowed: bool,
}

fn crate_rows() -> Vec<CrateRow> {
    doc_table("crates")
        .into_iter()
        .map(|cells| {
            assert_eq!(cells.len(), 5, "a crates row has 5 cells: {cells:?}");
            let one = |c: &str| {
                let t = ticked(c);
                assert_eq!(t.len(), 1, "one name in backticks expected: {c}");
                t[0].clone()
            };
            let unsafe_cell = cells[4].to_lowercase();
            assert!(
                unsafe_cell.starts_with("yes") || unsafe_cell.starts_with("no"),
                "the `unsafe` cell says yes or no: {}",
                cells[4]
            );
            CrateRow {
                name: one(&cells[0]),
                folder: one(&cells[1]).trim_end_matches('/').to_string(),
                may: ticked(&cells[2]),
                dev: ticked(&cells[3]),
                unsafe_allowed: unsafe_cell.starts_with("yes"),
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// cargo metadata

struct Package {
    name: String,
    /// The manifest's folder, relative to the root ("." for the root crate).
    folder: String,
    /// (dependency, kind: "normal", "dev" or "build").
    deps: Vec<(String, String)>,
    /// (target kinds joined, target name, crate root file).
    targets: Vec<(String, String, PathBuf)>,
}

fn metadata() -> Vec<Package> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata's JSON");
    let root = root();
    json["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .map(|p| {
            let manifest = PathBuf::from(p["manifest_path"].as_str().expect("manifest_path"));
            let dir = manifest.parent().expect("manifest folder");
            let folder = match dir.strip_prefix(&root).expect("a member under the root") {
                rel if rel.as_os_str().is_empty() => ".".to_string(),
                rel => rel.to_string_lossy().into_owned(),
            };
            let deps = p["dependencies"]
                .as_array()
                .expect("dependencies")
                .iter()
                .map(|d| {
                    let name = d["name"].as_str().expect("dependency name").to_string();
                    let kind = d["kind"].as_str().unwrap_or("normal").to_string();
                    (name, kind)
                })
                .collect();
            let targets = p["targets"]
                .as_array()
                .expect("targets")
                .iter()
                .map(|t| {
                    let kinds: Vec<&str> = t["kind"]
                        .as_array()
                        .expect("kind")
                        .iter()
                        .map(|k| k.as_str().expect("a kind"))
                        .collect();
                    (
                        kinds.join(","),
                        t["name"].as_str().expect("target name").to_string(),
                        PathBuf::from(t["src_path"].as_str().expect("src_path")),
                    )
                })
                .collect();
            Package {
                name: p["name"].as_str().expect("name").to_string(),
                folder,
                deps,
                targets,
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// (a) The crate layering

/// Every workspace dependency, and every outside crate the table names (`fmi-sys`, `fmi`,
/// `libloading`), must be allowed by the crate's row; the rows cover the workspace exactly.
fn layering_violations(packages: &[Package], rows: &[CrateRow]) -> Vec<String> {
    let mut bad = Vec::new();
    let members: BTreeSet<&str> = packages.iter().map(|p| p.name.as_str()).collect();
    let watched: BTreeSet<&str> = rows
        .iter()
        .flat_map(|r| r.may.iter().chain(&r.dev))
        .map(String::as_str)
        .chain(members.iter().copied())
        .collect();
    for (i, row) in rows.iter().enumerate() {
        if !members.contains(row.name.as_str()) {
            bad.push(format!(
                "ARCHITECTURE.md names `{}`, which is no workspace crate",
                row.name
            ));
        }
        for dep in &row.may {
            let above = rows[..i].iter().any(|r| &r.name == dep);
            if members.contains(dep.as_str()) && !above {
                bad.push(format!(
                    "ARCHITECTURE.md lets `{}` depend on `{dep}`, which is not above it: the rows are the layers, top down",
                    row.name
                ));
            }
        }
    }
    for p in packages {
        let Some(row) = rows.iter().find(|r| r.name == p.name) else {
            bad.push(format!(
                "workspace crate `{}` has no row in ARCHITECTURE.md",
                p.name
            ));
            continue;
        };
        if row.folder != p.folder {
            bad.push(format!(
                "`{}` lives in `{}/`, ARCHITECTURE.md says `{}/`",
                p.name, p.folder, row.folder
            ));
        }
        for (dep, kind) in &p.deps {
            if !watched.contains(dep.as_str()) {
                continue;
            }
            let allowed = row.may.contains(dep) || (kind == "dev" && row.dev.contains(dep));
            if !allowed {
                bad.push(format!(
                    "`{}` has a {kind} dependency on `{dep}`, which ARCHITECTURE.md's table does not allow",
                    p.name
                ));
            }
        }
    }
    bad
}

#[test]
fn the_crates_depend_only_as_the_layering_table_allows() {
    let bad = layering_violations(&metadata(), &crate_rows());
    assert!(bad.is_empty(), "crate layering:\n  {}", bad.join("\n  "));
}

#[test]
fn the_layering_check_sees_a_forbidden_dependency() {
    // The same check on the real table, with a model that reaches for the C types and the
    // description for a model: both must be refused.
    let mut packages = metadata();
    let rows = crate_rows();
    for (name, dep) in [("fmu-plant", "fmi-sys"), ("model-description", "fmu-plant")] {
        let p = packages.iter_mut().find(|p| p.name == name).expect(name);
        p.deps.push((dep.to_string(), "normal".to_string()));
    }
    let bad = layering_violations(&packages, &rows);
    assert_eq!(bad.len(), 2, "{bad:#?}");
    for expected in [
        "`model-description` has a normal dependency on `fmu-plant`",
        "`fmu-plant` has a normal dependency on `fmi-sys`",
    ] {
        assert!(
            bad.iter().any(|b| b.contains(expected)),
            "{expected}: {bad:#?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// A light Rust lexer: identifiers, string contents (for `#[path]`), `::`, other punctuation.

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Str(String),
    Sym(&'static str),
    Punct(char),
}

struct Token {
    tok: Tok,
    line: usize,
}

fn lex(src: &str) -> Vec<Token> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    let ident_start = |ch: char| ch.is_alphabetic() || ch == '_';
    let ident_char = |ch: char| ch.is_alphanumeric() || ch == '_';
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied().unwrap_or('\0');
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && next == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    line += usize::from(c[i] == '\n');
                    i += 1;
                }
            }
        } else if let Some((len, hashes)) = raw_string_start(&c[i..]) {
            // r"..", r#".."#, br"..", cr"..": no escapes, ends at '"' and the same hashes.
            let start_line = line;
            i += len;
            let body_start = i;
            loop {
                assert!(i < c.len(), "unterminated raw string at line {start_line}");
                if c[i] == '"'
                    && c[i + 1..]
                        .iter()
                        .take(hashes)
                        .filter(|&&h| h == '#')
                        .count()
                        == hashes
                {
                    break;
                }
                line += usize::from(c[i] == '\n');
                i += 1;
            }
            out.push(Token {
                tok: Tok::Str(c[body_start..i].iter().collect()),
                line: start_line,
            });
            i += 1 + hashes;
        } else if ch == '"' || ((ch == 'b' || ch == 'c') && next == '"') {
            let start_line = line;
            i += if ch == '"' { 1 } else { 2 };
            let mut s = String::new();
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                line += usize::from(c[i] == '\n');
                s.push(c[i]);
                i += 1;
            }
            out.push(Token {
                tok: Tok::Str(s),
                line: start_line,
            });
            i += 1;
        } else if ch == '\'' || (ch == 'b' && next == '\'') {
            // A char literal ('a', '\n', '\u{1F600}', b'a') or a lifetime / label ('a, 'static).
            let j = if ch == 'b' { i + 1 } else { i };
            if c.get(j + 1) == Some(&'\\') {
                // Past the escaped character, which may itself be a quote.
                let mut k = j + 3;
                while k < c.len() && c[k] != '\'' {
                    k += 1;
                }
                i = k + 1;
            } else if c.get(j + 2) == Some(&'\'') {
                i = j + 3;
            } else {
                i = j + 1;
                while i < c.len() && ident_char(c[i]) {
                    i += 1;
                }
            }
        } else if (ch == '$' && ident_start(next)) || ident_start(ch) {
            let start = i;
            i += 1;
            while i < c.len() && ident_char(c[i]) {
                i += 1;
            }
            let mut word: String = c[start..i].iter().collect();
            if word == "r" && c.get(i) == Some(&'#') {
                // A raw identifier, r#type.
                let s = i + 1;
                i = s;
                while i < c.len() && ident_char(c[i]) {
                    i += 1;
                }
                word = c[s..i].iter().collect();
            }
            out.push(Token {
                tok: Tok::Ident(word),
                line,
            });
        } else if ch.is_ascii_digit() {
            // A number: digits, suffixes, a fraction and an exponent; only its extent matters.
            while i < c.len()
                && (ident_char(c[i])
                    || (c[i] == '.' && c.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
                    || ((c[i] == '+' || c[i] == '-') && matches!(c[i - 1], 'e' | 'E')))
            {
                i += 1;
            }
        } else if ch == ':' && next == ':' {
            out.push(Token {
                tok: Tok::Sym("::"),
                line,
            });
            i += 2;
        } else {
            out.push(Token {
                tok: Tok::Punct(ch),
                line,
            });
            i += 1;
        }
    }
    out
}

/// The length of a raw string's opening (`r#"` is 3) and its number of hashes.
fn raw_string_start(c: &[char]) -> Option<(usize, usize)> {
    let mut k = match c {
        ['r', ..] => 1,
        ['b' | 'c', 'r', ..] => 2,
        _ => return None,
    };
    let hashes = c[k..].iter().take_while(|&&h| h == '#').count();
    k += hashes;
    (c.get(k) == Some(&'"')).then_some((k + 1, hashes))
}

// ---------------------------------------------------------------------------------------------
// (b) No `unsafe` where the table says none

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("a folder entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The FMI layers and the parts of them that are the C side: their bindings and C-ABI layer.
const FMI_LAYERS: &[&str] = &["fmi2_slave", "fmi3_slave"];
const C_SIDE: &[&str] = &["sys", "abi", "__abi"];

/// The lines with an `unsafe` or `extern` keyword or a path to the C side of an FMI layer
/// (`fmi2_slave::sys`, `fmi3_slave::abi`, ...), not in a comment or string.
fn ffi_lines(src: &str) -> Vec<usize> {
    let toks = lex(src);
    let word = |k: usize| match toks.get(k).map(|t| &t.tok) {
        Some(Tok::Ident(w)) => w.as_str(),
        _ => "",
    };
    let c_side = |path: &[String]| {
        path.len() > 1
            && FMI_LAYERS.contains(&path[0].as_str())
            && C_SIDE.contains(&path[1].as_str())
    };
    let mut lines = Vec::new();
    for (k, t) in toks.iter().enumerate() {
        let hit = match word(k) {
            "unsafe" | "extern" => true,
            "use" => {
                let (mut j, mut entries) = (k + 1, Vec::new());
                parse_use_tree(&toks, &mut j, Vec::new(), &mut entries);
                entries.iter().any(|(path, _)| c_side(path))
            }
            w if FMI_LAYERS.contains(&w) => {
                toks.get(k + 1).map(|t| &t.tok) == Some(&Tok::Sym("::"))
                    && C_SIDE.contains(&word(k + 2))
                    && word(k.wrapping_sub(1)) != "use"
            }
            _ => false,
        };
        if hit {
            lines.push(t.line);
        }
    }
    lines
}

/// [`ffi_lines`] in the `src/` of the crates whose row says "no", as (file relative to the root,
/// trimmed line).
fn unsafe_uses(rows: &[CrateRow]) -> Vec<(String, String)> {
    let root = root();
    let mut found = Vec::new();
    for row in rows.iter().filter(|r| !r.unsafe_allowed) {
        let mut files = Vec::new();
        rust_files(&root.join(&row.folder).join("src"), &mut files);
        files.sort();
        for file in files {
            let src = std::fs::read_to_string(&file).expect("a source file");
            let lines: Vec<&str> = src.lines().collect();
            let rel = file.strip_prefix(&root).expect("under the root");
            for line in ffi_lines(&src) {
                let text = lines[line - 1].trim().to_string();
                found.push((rel.to_string_lossy().into_owned(), text));
            }
        }
    }
    found
}

#[test]
fn no_unsafe_and_no_ffi_where_the_table_says_none() {
    let rows = crate_rows();
    for must in ["fmu-plant", "fmu-controller", "ode", "model-description"] {
        let row = rows.iter().find(|r| r.name == must).expect(must);
        assert!(
            !row.unsafe_allowed,
            "ARCHITECTURE.md must keep `unsafe` out of {must}"
        );
    }
    let found = unsafe_uses(&rows);
    let known: Vec<(String, String)> = KNOWN_UNSAFE
        .iter()
        .map(|(f, l)| (f.to_string(), l.to_string()))
        .collect();
    let new: Vec<_> = found.iter().filter(|u| !known.contains(u)).collect();
    let gone: Vec<_> = known.iter().filter(|k| !found.contains(k)).collect();
    assert!(
        new.is_empty(),
        "`unsafe` or FFI where ARCHITECTURE.md allows none: {new:#?}"
    );
    assert!(
        gone.is_empty(),
        "listed in KNOWN_UNSAFE but no longer there (remove it from the list): {gone:#?}"
    );
}

#[test]
fn the_lexer_sees_unsafe_and_ffi_only_as_code() {
    let src = "// unsafe\n/* unsafe /* nested */ unsafe */ let s = \"unsafe\";\nlet r = r#\"unsafe\"#;\n\
               let c = '\"'; let l: &'static str = \"\";\nunsafe { x() }\n\
               use fmi2_slave::{Log, Model};\nuse fmi2_slave::{Log, sys::fmi2Status};\n\
               let s = fmi3_slave::abi::slot(); let t = fmi2_slave::Status::Ok;\n\
               extern \"C\" fn f() {}\n";
    assert_eq!(ffi_lines(src), [5, 7, 8, 9]);
}

// ---------------------------------------------------------------------------------------------
// (c) The module graph

#[derive(Default)]
struct Module {
    /// The module's path in its crate ("" for the crate root, "abi::guard").
    name: String,
    file: PathBuf,
    parent: Option<usize>,
    children: BTreeMap<String, usize>,
    /// Items defined at the module's top level (fn, struct, enum, trait, type, const, static).
    items: BTreeSet<String>,
    /// Names a `use` brings into scope, with the path as written.
    bindings: BTreeMap<String, Vec<String>>,
    /// Glob imports and re-exports, as written.
    globs: Vec<Vec<String>>,
    /// Paths this module depends on: its private `use`s and the paths in its code.
    refs: Vec<(Vec<String>, usize)>,
}

struct Crate {
    modules: Vec<Module>,
}

/// What a path names: a module, or an item of a module.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Target {
    Module(usize),
    ItemIn(usize),
}

impl Target {
    fn module(self) -> usize {
        match self {
            Target::Module(m) | Target::ItemIn(m) => m,
        }
    }
}

const ITEM_KEYWORDS: &[&str] = &[
    "fn", "struct", "enum", "trait", "type", "const", "static", "union",
];

impl Crate {
    fn parse(root_file: &Path) -> Crate {
        let mut krate = Crate {
            modules: vec![Module {
                file: root_file.to_path_buf(),
                ..Module::default()
            }],
        };
        krate.parse_file(0, root_file, true);
        krate
    }

    fn child(&mut self, parent: usize, name: &str, file: PathBuf) -> usize {
        let full = match self.modules[parent].name.as_str() {
            "" => name.to_string(),
            p => format!("{p}::{name}"),
        };
        self.modules.push(Module {
            name: full,
            file,
            parent: Some(parent),
            ..Module::default()
        });
        let id = self.modules.len() - 1;
        self.modules[parent].children.insert(name.to_string(), id);
        id
    }

    /// Reads one file as the body of `module`; `owns_dir` when its child modules live in its own
    /// folder (a crate root or mod.rs) rather than in a folder named after it.
    fn parse_file(&mut self, module: usize, file: &Path, owns_dir: bool) {
        let src =
            std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let toks = lex(&src);
        let dir = file.parent().expect("a folder").to_path_buf();
        let child_dir = if owns_dir {
            dir.clone()
        } else {
            dir.join(file.file_stem().expect("a file name"))
        };
        // One entry per open brace: the inline module it opens, if it does.
        let mut braces: Vec<Option<usize>> = Vec::new();
        let mut path_attr: Option<String> = None;
        let ident = |k: usize| match toks.get(k).map(|t| &t.tok) {
            Some(Tok::Ident(s)) => Some(s.as_str()),
            _ => None,
        };
        let is = |k: usize, p: char| toks.get(k).map(|t| &t.tok) == Some(&Tok::Punct(p));
        let is_path_sep = |k: usize| toks.get(k).map(|t| &t.tok) == Some(&Tok::Sym("::"));
        let mut i = 0;
        while i < toks.len() {
            let current = braces.iter().rev().find_map(|b| *b).unwrap_or(module);
            let top_level = braces.last().is_none_or(|b| b.is_some());
            match &toks[i].tok {
                Tok::Punct('#') if is(i + 1, '[') || (is(i + 1, '!') && is(i + 2, '[')) => {
                    // An attribute: skipped whole, but for `#[path = "..."]`.
                    let open = if is(i + 1, '[') { i + 1 } else { i + 2 };
                    let mut depth = 0;
                    let mut k = open;
                    while k < toks.len() {
                        match toks[k].tok {
                            Tok::Punct('[') => depth += 1,
                            Tok::Punct(']') => {
                                depth -= 1;
                                if depth == 0 {
                                    break;
                                }
                            }
                            _ => {}
                        }
                        k += 1;
                    }
                    if ident(open + 1) == Some("path")
                        && is(open + 2, '=')
                        && let Some(Tok::Str(p)) = toks.get(open + 3).map(|t| &t.tok)
                    {
                        path_attr = Some(p.clone());
                    }
                    i = k + 1;
                    continue;
                }
                Tok::Punct('{') => braces.push(None),
                Tok::Punct('}') => {
                    braces.pop();
                }
                Tok::Ident(w) if w == "mod" && ident(i + 1).is_some() => {
                    let name = ident(i + 1).expect("checked").to_string();
                    if is(i + 2, ';') {
                        let file = match path_attr.take() {
                            Some(p) => dir.join(p),
                            None => {
                                let flat = child_dir.join(format!("{name}.rs"));
                                if flat.exists() {
                                    flat
                                } else {
                                    child_dir.join(&name).join("mod.rs")
                                }
                            }
                        };
                        let id = self.child(current, &name, file.clone());
                        let owns = file.file_name().is_some_and(|f| f == "mod.rs");
                        self.parse_file(id, &file, owns);
                        i += 3;
                        continue;
                    }
                    if is(i + 2, '{') {
                        let id = self.child(current, &name, file.to_path_buf());
                        braces.push(Some(id));
                        path_attr = None;
                        i += 3;
                        continue;
                    }
                }
                Tok::Ident(w) if w == "use" && !is(i + 1, '<') => {
                    let reexport = visibility_before(&toks, i);
                    let mut k = i + 1;
                    let mut entries = Vec::new();
                    parse_use_tree(&toks, &mut k, Vec::new(), &mut entries);
                    while k < toks.len() && toks[k].tok != Tok::Punct(';') {
                        k += 1;
                    }
                    k += 1;
                    let m = &mut self.modules[current];
                    for (path, binding) in entries {
                        match binding {
                            UseBinding::Glob => m.globs.push(path.clone()),
                            UseBinding::Name(n) => {
                                m.bindings.insert(n, path.clone());
                            }
                            UseBinding::Underscore => {}
                        }
                        if !reexport {
                            m.refs.push((path, toks[i].line));
                        }
                    }
                    i = k;
                    continue;
                }
                Tok::Ident(w) if top_level && ITEM_KEYWORDS.contains(&w.as_str()) => {
                    if let Some(name) = ident(i + 1) {
                        self.modules[current].items.insert(name.to_string());
                    }
                }
                Tok::Ident(w)
                    if is_path_sep(i + 1)
                        && !is_path_sep(i.wrapping_sub(1))
                        && !w.starts_with('$') =>
                {
                    // A path in code: crate::a::b, super::x, child::f, Binding::Variant.
                    let mut path = vec![w.clone()];
                    let mut k = i + 1;
                    while is_path_sep(k) {
                        match ident(k + 1) {
                            Some(s) => path.push(s.to_string()),
                            None => break,
                        }
                        k += 2;
                    }
                    self.modules[current].refs.push((path, toks[i].line));
                    i = k;
                    continue;
                }
                _ => {}
            }
            i += 1;
        }
    }

    /// The module a path written in `from` names, or the module of the item it names; `None` for
    /// a path outside the crate (another crate, the prelude, a generic parameter).
    fn resolve(&self, from: usize, path: &[String], depth: u32) -> Option<Target> {
        if depth > 32 || path.is_empty() {
            return None;
        }
        let (start, rest) = match path[0].as_str() {
            "crate" => (Target::Module(0), &path[1..]),
            "self" => (Target::Module(from), &path[1..]),
            "super" => {
                let mut m = from;
                let mut k = 0;
                while path.get(k).is_some_and(|s| s == "super") {
                    m = self.modules[m].parent?;
                    k += 1;
                }
                (Target::Module(m), &path[k..])
            }
            first => {
                // A name in scope: a child module or a `use` binding of this module (a `use`
                // inside a function body counts as the module's). Anything else is another
                // crate, the prelude, or a local name.
                let m = &self.modules[from];
                if let Some(&c) = m.children.get(first) {
                    (Target::Module(c), &path[1..])
                } else if let Some(b) = m.bindings.get(first) {
                    if b.len() == 1 && b[0] == first {
                        return None; // `use other_crate;`
                    }
                    (self.resolve(from, b, depth + 1)?, &path[1..])
                } else {
                    return None;
                }
            }
        };
        match start {
            Target::Module(m) => self.walk(m, rest, depth),
            item => Some(item),
        }
    }

    /// Follows the rest of a path from module `m`.
    fn walk(&self, mut m: usize, rest: &[String], depth: u32) -> Option<Target> {
        for (k, seg) in rest.iter().enumerate() {
            let module = &self.modules[m];
            if let Some(&c) = module.children.get(seg) {
                m = c;
                continue;
            }
            if module.items.contains(seg) {
                return Some(Target::ItemIn(m));
            }
            if let Some(b) = module.bindings.get(seg) {
                return match self.resolve(m, b, depth + 1)? {
                    Target::Module(t) => self.walk(t, &rest[k + 1..], depth + 1),
                    item => Some(item),
                };
            }
            for glob in &module.globs {
                if let Some(Target::Module(g)) = self.resolve(m, glob, depth + 1) {
                    let gm = &self.modules[g];
                    if gm.children.contains_key(seg)
                        || gm.items.contains(seg)
                        || gm.bindings.contains_key(seg)
                    {
                        return self.walk(g, &rest[k..], depth + 1);
                    }
                }
            }
            // An item the parser does not see (made by a macro): it lives here.
            return Some(Target::ItemIn(m));
        }
        Some(Target::Module(m))
    }

    /// Module dependencies: (from, to) -> where (file:line) the first path making it is.
    fn edges(&self) -> BTreeMap<(usize, usize), String> {
        let mut edges = BTreeMap::new();
        for (from, m) in self.modules.iter().enumerate() {
            for (path, line) in &m.refs {
                let Some(target) = self.resolve(from, path, 0) else {
                    continue;
                };
                let to = target.module();
                if to != from {
                    edges.entry((from, to)).or_insert_with(|| {
                        format!("{}:{line} `{}`", rel(&m.file), path.join("::"))
                    });
                }
            }
        }
        edges
    }

    /// Whether `to` can be reached from `from` along `edges`.
    fn reaches(&self, edges: &BTreeMap<(usize, usize), String>, from: usize, to: usize) -> bool {
        let mut seen = vec![false; self.modules.len()];
        let mut todo = vec![from];
        while let Some(m) = todo.pop() {
            if m == to {
                return true;
            }
            if !std::mem::replace(&mut seen[m], true) {
                todo.extend(edges.keys().filter(|&&(a, _)| a == m).map(|&(_, b)| b));
            }
        }
        false
    }

    /// The strongly connected components of more than one module along `edges` (Tarjan's
    /// algorithm): the circles.
    fn circles(&self, edges: &BTreeMap<(usize, usize), String>) -> Vec<Vec<usize>> {
        let n = self.modules.len();
        let mut adj = vec![Vec::new(); n];
        for &(a, b) in edges.keys() {
            adj[a].push(b);
        }
        struct Tarjan<'a> {
            adj: &'a [Vec<usize>],
            index: Vec<Option<usize>>,
            low: Vec<usize>,
            on_stack: Vec<bool>,
            stack: Vec<usize>,
            next: usize,
            out: Vec<Vec<usize>>,
        }
        impl Tarjan<'_> {
            fn visit(&mut self, v: usize) {
                self.index[v] = Some(self.next);
                self.low[v] = self.next;
                self.next += 1;
                self.stack.push(v);
                self.on_stack[v] = true;
                for k in 0..self.adj[v].len() {
                    let w = self.adj[v][k];
                    match self.index[w] {
                        None => {
                            self.visit(w);
                            self.low[v] = self.low[v].min(self.low[w]);
                        }
                        Some(iw) if self.on_stack[w] => self.low[v] = self.low[v].min(iw),
                        Some(_) => {}
                    }
                }
                if Some(self.low[v]) == self.index[v] {
                    let mut scc = Vec::new();
                    loop {
                        let w = self.stack.pop().expect("on the stack");
                        self.on_stack[w] = false;
                        scc.push(w);
                        if w == v {
                            break;
                        }
                    }
                    if scc.len() > 1 {
                        scc.sort();
                        self.out.push(scc);
                    }
                }
            }
        }
        let mut t = Tarjan {
            adj: &adj,
            index: vec![None; n],
            low: vec![0; n],
            on_stack: vec![false; n],
            stack: Vec::new(),
            next: 0,
            out: Vec::new(),
        };
        for v in 0..n {
            if t.index[v].is_none() {
                t.visit(v);
            }
        }
        t.out
    }

    /// The edges inside a circle, with where each is made.
    fn describe(&self, edges: &BTreeMap<(usize, usize), String>, scc: &[usize]) -> String {
        let mut s = String::new();
        for (&(a, b), at) in edges {
            if scc.contains(&a) && scc.contains(&b) {
                let name = |m: usize| match self.modules[m].name.as_str() {
                    "" => "crate".to_string(),
                    n => n.to_string(),
                };
                let _ = writeln!(s, "      {} -> {} ({at})", name(a), name(b));
            }
        }
        s
    }
}

fn rel(file: &Path) -> String {
    file.strip_prefix(root())
        .unwrap_or(file)
        .to_string_lossy()
        .into_owned()
}

/// Whether the `use` at `i` has a visibility (`pub`, `pub(crate)`, `pub(super)`, ...): then it
/// is a re-export.
fn visibility_before(toks: &[Token], i: usize) -> bool {
    let Some(mut k) = i.checked_sub(1) else {
        return false;
    };
    if toks[k].tok == Tok::Punct(')') {
        while k > 0 && toks[k].tok != Tok::Punct('(') {
            k -= 1;
        }
        let Some(before) = k.checked_sub(1) else {
            return false;
        };
        k = before;
    }
    toks[k].tok == Tok::Ident("pub".into())
}

enum UseBinding {
    Name(String),
    Glob,
    Underscore,
}

/// One `use` tree from `*k` (after `use`, or inside braces) to `;`, `,` or `}`: every leaf path
/// with the name it binds.
fn parse_use_tree(
    toks: &[Token],
    k: &mut usize,
    prefix: Vec<String>,
    out: &mut Vec<(Vec<String>, UseBinding)>,
) {
    let mut path = prefix;
    if toks.get(*k).map(|t| &t.tok) == Some(&Tok::Sym("::")) {
        *k += 1; // `use ::std::...`
    }
    loop {
        match toks.get(*k).map(|t| &t.tok) {
            Some(Tok::Ident(s)) => {
                let s = s.clone();
                *k += 1;
                if toks.get(*k).map(|t| &t.tok) == Some(&Tok::Sym("::")) {
                    path.push(s);
                    *k += 1;
                    continue;
                }
                // A leaf: `name`, `self`, `name as alias`.
                let binding = if s == "self" {
                    path.last().cloned().unwrap_or_default()
                } else {
                    path.push(s.clone());
                    s
                };
                let bind = if toks.get(*k).map(|t| &t.tok) == Some(&Tok::Ident("as".into())) {
                    *k += 2;
                    match toks.get(*k - 1).map(|t| &t.tok) {
                        Some(Tok::Ident(a)) if a != "_" => UseBinding::Name(a.clone()),
                        _ => UseBinding::Underscore,
                    }
                } else {
                    UseBinding::Name(binding)
                };
                out.push((path, bind));
                break;
            }
            Some(Tok::Punct('*')) => {
                *k += 1;
                out.push((path, UseBinding::Glob));
                break;
            }
            Some(Tok::Punct('{')) => {
                *k += 1;
                loop {
                    match toks.get(*k).map(|t| &t.tok) {
                        Some(Tok::Punct('}')) => {
                            *k += 1;
                            break;
                        }
                        Some(Tok::Punct(',')) => *k += 1,
                        None => break,
                        _ => parse_use_tree(toks, k, path.clone(), out),
                    }
                }
                break;
            }
            _ => break,
        }
    }
}

/// Every crate of the workspace (each target of each package), parsed once per root file.
fn all_crates() -> Vec<(String, Crate)> {
    let mut seen = BTreeSet::new();
    let mut crates = Vec::new();
    for p in metadata() {
        for (_, _, src) in &p.targets {
            if seen.insert(src.clone()) {
                crates.push((p.name.clone(), Crate::parse(src)));
            }
        }
    }
    crates
}

#[test]
fn no_new_module_circle() {
    let mut new = Vec::new();
    let mut known_seen = BTreeSet::new();
    for (package, krate) in all_crates() {
        let name = |m: usize| krate.modules[m].name.as_str();
        let edges = krate.edges();
        let known = |a: usize, b: usize| {
            KNOWN_BACK_EDGES
                .iter()
                .any(|&(p, ka, kb)| p == package && ka == name(a) && kb == name(b))
        };
        for &(a, b) in edges.keys() {
            // A listed edge counts as seen only while it still closes a circle (b reaches a).
            if known(a, b) && krate.reaches(&edges, b, a) {
                known_seen.insert((package.clone(), name(a).to_string(), name(b).to_string()));
            }
        }
        let rest: BTreeMap<(usize, usize), String> = edges
            .into_iter()
            .filter(|&((a, b), _)| !known(a, b))
            .collect();
        for scc in krate.circles(&rest) {
            let mut names: Vec<&str> = scc.iter().map(|&m| name(m)).collect();
            names.sort();
            let line = format!(
                "  {package}: {}\n{}",
                names.join(" <-> "),
                krate.describe(&rest, &scc)
            );
            if !new.contains(&line) {
                new.push(line);
            }
        }
    }
    assert!(new.is_empty(), "new module circles:\n{}", new.join(""));
    for &(p, a, b) in KNOWN_BACK_EDGES {
        assert!(
            known_seen.contains(&(p.to_string(), a.to_string(), b.to_string())),
            "the listed back edge {p}: {a} -> {b} no longer closes a circle: remove it from KNOWN_BACK_EDGES"
        );
    }
}

#[test]
fn the_module_graph_sees_a_circle_and_resolves_reexports() {
    // A crate written to the parser: a circle through a re-export at the root and a glob
    // re-export, and a child that only uses its parent (no circle).
    let dir = std::env::temp_dir().join(format!("architecture-test-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("abi")).expect("a temporary folder");
    let files = [
        (
            "lib.rs",
            "mod abi; mod a; mod b;\npub use a::Alpha;\n/* mod c; */\n",
        ),
        ("abi/mod.rs", "mod inner;\npub use inner::*;\n"),
        ("abi/inner.rs", "pub fn call() { crate::Alpha::new(); }\n"),
        (
            "a.rs",
            "pub struct Alpha;\nfn f() { crate::abi::call(); }\n#[cfg(test)]\nmod tests { use super::*; }\n",
        ),
        (
            "b.rs",
            "use crate::{a::Alpha as A, abi};\nfn g() -> &'static str { \"crate::a::x\" }\n",
        ),
    ];
    for (name, text) in files {
        std::fs::write(dir.join(name), text).expect("a temporary file");
    }
    let krate = Crate::parse(&dir.join("lib.rs"));
    let name = |m: usize| krate.modules[m].name.clone();
    let circles: Vec<Vec<String>> = krate
        .circles(&krate.edges())
        .iter()
        .map(|scc| {
            let mut names: Vec<String> = scc.iter().map(|&m| name(m)).collect();
            names.sort();
            names
        })
        .collect();
    std::fs::remove_dir_all(&dir).expect("cleaned up");
    assert_eq!(circles, [vec!["a".to_string(), "abi::inner".to_string()]]);
    let edges: BTreeSet<(String, String)> = krate
        .edges()
        .keys()
        .map(|&(a, b)| (name(a), name(b)))
        .collect();
    let expected: BTreeSet<(String, String)> = [
        ("a", "abi::inner"),
        ("a::tests", "a"),
        ("abi::inner", "a"),
        ("b", "a"),
        ("b", "abi"),
    ]
    .iter()
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect();
    assert_eq!(edges, expected);
}

// ---------------------------------------------------------------------------------------------
// The root crate's folders

#[test]
fn the_root_crates_folders_use_each_other_as_the_table_allows() {
    let allowed: BTreeMap<String, Vec<String>> = doc_table("root-modules")
        .into_iter()
        .map(|cells| {
            assert_eq!(cells.len(), 3, "a root-modules row has 3 cells: {cells:?}");
            let t = ticked(&cells[0]);
            assert_eq!(t.len(), 1, "one module per row: {}", cells[0]);
            let name = t[0]
                .trim_start_matches("src/")
                .trim_end_matches('/')
                .trim_end_matches(".rs");
            (
                name.to_string(),
                ticked(&cells[1])
                    .iter()
                    .map(|m| {
                        m.trim_start_matches("src/")
                            .trim_end_matches('/')
                            .trim_end_matches(".rs")
                            .to_string()
                    })
                    .collect(),
            )
        })
        .collect();
    let krate = Crate::parse(&root().join("src/lib.rs"));
    let tops: BTreeSet<String> = krate.modules[0].children.keys().cloned().collect();
    let rows: BTreeSet<String> = allowed.keys().cloned().collect();
    assert_eq!(
        tops, rows,
        "src/lib.rs's modules against ARCHITECTURE.md's root-modules table"
    );
    let top = |m: usize| {
        krate.modules[m]
            .name
            .split("::")
            .next()
            .expect("a name")
            .to_string()
    };
    let mut bad = Vec::new();
    for (&(a, b), at) in &krate.edges() {
        let (ta, tb) = (top(a), top(b));
        if b == 0 || ta == tb {
            continue;
        }
        if !allowed[&ta].contains(&tb) {
            bad.push(format!("{ta} uses {tb}: {at}"));
        }
    }
    assert!(
        bad.is_empty(),
        "the root crate's folders:\n  {}",
        bad.join("\n  ")
    );
}
