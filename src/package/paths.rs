//! Where the workspace is that the FMUs are built from, and its cargo target folder. Both are
//! found when the command runs, never baked in when it is built, so that a copied or moved
//! binary works on the checkout it is run in: the workspace given with `--workspace`
//! ([`choose_workspace`]), else the nearest folder at or above the current directory whose
//! `Cargo.toml` is this project's workspace manifest.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The package the workspace manifest declares: a manifest with a `[workspace]` table and this
/// package is a lugre-servo checkout, not some other Rust workspace.
const ROOT_PACKAGE: &str = "name = \"lugre-servo\"";

static CHOSEN: OnceLock<PathBuf> = OnceLock::new();

/// Makes `dir` the workspace (the command's `--workspace`), after checking that it is one.
pub fn choose_workspace(dir: &Path) -> Result<(), String> {
    let dir = std::path::absolute(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    if !is_workspace(&dir) {
        return Err(format!(
            "--workspace {}: not a lugre-servo checkout (its Cargo.toml is not the workspace \
             manifest of the lugre-servo package)",
            dir.display()
        ));
    }
    let chosen = CHOSEN.get_or_init(|| dir.clone());
    if *chosen != dir {
        return Err(format!(
            "the workspace is {} already, not {}",
            chosen.display(),
            dir.display()
        ));
    }
    Ok(())
}

/// The workspace: the one chosen, else the one the current directory is in.
pub fn workspace_root() -> Result<PathBuf, String> {
    if let Some(dir) = CHOSEN.get() {
        return Ok(dir.clone());
    }
    let cwd =
        std::env::current_dir().map_err(|e| format!("cannot read the current directory: {e}"))?;
    find_workspace(&cwd)
}

/// The nearest folder at or above `start` that is a lugre-servo workspace.
pub fn find_workspace(start: &Path) -> Result<PathBuf, String> {
    start
        .ancestors()
        .find(|dir| is_workspace(dir))
        .map(Path::to_path_buf)
        .ok_or_else(|| {
            format!(
                "{} is not inside a lugre-servo checkout (no workspace Cargo.toml of the \
                 lugre-servo package in it or above it): run the command in the checkout, or \
                 name it with --workspace DIR",
                start.display()
            )
        })
}

fn is_workspace(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("Cargo.toml")).is_ok_and(|manifest| {
        let mut lines = manifest.lines().map(str::trim);
        let workspace = lines.clone().any(|l| l == "[workspace]");
        workspace && lines.any(|l| l == ROOT_PACKAGE)
    })
}

/// The workspace's cargo target folder: `$CARGO_TARGET_DIR` if set (as cargo reads it), else
/// `<workspace>/target`.
pub fn target_dir() -> Result<PathBuf, String> {
    match std::env::var_os("CARGO_TARGET_DIR").filter(|d| !d.is_empty()) {
        Some(dir) => std::path::absolute(&dir)
            .map_err(|e| format!("CARGO_TARGET_DIR {}: {e}", Path::new(&dir).display())),
        None => Ok(workspace_root()?.join("target")),
    }
}

#[cfg(test)]
mod tests {
    use super::find_workspace;

    #[test]
    fn the_workspace_is_found_from_any_folder_inside_it_and_not_from_outside() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        for inside in ["", "src/package", "perf/src", "fmu-plant/cdylib"] {
            assert_eq!(
                find_workspace(&root.join(inside)).unwrap(),
                root,
                "{inside}"
            );
        }
        let outside = std::env::temp_dir();
        let err = find_workspace(&outside).unwrap_err();
        assert!(err.contains("not inside a lugre-servo checkout"), "{err}");
        assert!(err.contains("--workspace DIR"), "{err}");
    }
}
