//! The Rust blocks of the project's pages, as doctests: `build.rs` writes one struct per page
//! (README.md, ARCHITECTURE.md, docs/**/*.md) whose doc is that page. They load the packaged
//! archives from `target/fmu/`, which `cargo test` does not write before it runs doctests, so
//! they exist only under `--cfg docs_examples`: `scripts/docs_check.py examples` runs them after
//! packaging (`RUSTDOCFLAGS="--cfg docs_examples" cargo test --doc -p lugre-servo -- docs_examples`).

include!(concat!(env!("OUT_DIR"), "/docs_pages.rs"));
