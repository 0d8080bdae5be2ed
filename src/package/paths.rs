//! Where the workspace and its cargo target folder are, as this binary was built.

use std::path::PathBuf;

/// The workspace this binary was built from.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The cargo target folder of the workspace.
pub fn target_dir() -> PathBuf {
    PathBuf::from(env!("LUGRE_TARGET_DIR"))
}
