//! Hands every page of the project (README.md, ARCHITECTURE.md, docs/**/*.md) to rustdoc: it
//! writes `$OUT_DIR/docs_pages.rs`, one struct per page whose doc comment is that page, and
//! `src/docs_examples.rs` includes it. So each page's Rust blocks are doctests (run under
//! `--cfg docs_examples` by `scripts/docs_check.py examples`, after packaging), and a new page is
//! covered the moment it is written, with no list to keep by hand.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it"));
    let mut pages = vec![PathBuf::from("README.md"), PathBuf::from("ARCHITECTURE.md")];
    collect_pages(&root, Path::new("docs"), &mut pages);
    let mut code = String::new();
    for (i, page) in pages.iter().enumerate() {
        let rel = page
            .to_str()
            .expect("page paths are UTF-8")
            .replace('\\', "/");
        // The path is joined at compile time, so nothing of this checkout is baked in here.
        let _ = writeln!(
            code,
            "#[doc = include_str!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/{rel}\"))]\n\
             pub struct Page{i};"
        );
    }
    std::fs::write(out.join("docs_pages.rs"), code).expect("OUT_DIR is writable");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=README.md");
    println!("cargo:rerun-if-changed=ARCHITECTURE.md");
    println!("cargo:rerun-if-changed=docs");
}

/// The `.md` files below `root/dir`, as paths relative to `root`, sorted so that the generated
/// file does not depend on the order the file system lists them in.
fn collect_pages(root: &Path, dir: &Path, pages: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
        return;
    };
    let mut names: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| dir.join(e.file_name()))
        .collect();
    names.sort();
    for rel in names {
        if root.join(&rel).is_dir() {
            collect_pages(root, &rel, pages);
        } else if rel.extension().is_some_and(|e| e == "md") {
            pages.push(rel);
        }
    }
}
