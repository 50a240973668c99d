//! Where the packaged FMUs are: their file names, the environment variables that point an
//! importer at another file, and the target directory. `cargo xtask fmu` writes them here; the
//! CLI's FMU backends and the FMU tests read them from here, so the three cannot drift apart.

use crate::model_description::MODEL_NAME;
use std::path::{Path, PathBuf};

/// The two FMI versions the FMU is packaged for (one `.fmu` file each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi {
    V2,
    V3,
}

impl Fmi {
    /// The FMU's file name in [`fmu_dir`].
    pub fn file_name(self) -> String {
        match self {
            Fmi::V2 => format!("{MODEL_NAME}.fmu"),
            Fmi::V3 => format!("{MODEL_NAME}-fmi3.fmu"),
        }
    }

    /// The environment variable that makes an importer (the CLI, the tests) load another file.
    pub fn env_var(self) -> &'static str {
        match self {
            Fmi::V2 => "ISOLATOR_FMU",
            Fmi::V3 => "ISOLATOR_FMU3",
        }
    }
}

/// The workspace's root directory (this crate is `fmu/description/` in it).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("the description crate lives at fmu/description in the workspace")
        .to_path_buf()
}

/// Cargo's target directory: $CARGO_TARGET_DIR, else the workspace's `target/`.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// The directory `cargo xtask fmu` writes both FMUs and their cross-check files to.
pub fn fmu_dir() -> PathBuf {
    target_dir().join("fmu")
}

/// The FMU `cargo xtask fmu` writes for `fmi`.
pub fn built_fmu(fmi: Fmi) -> PathBuf {
    fmu_dir().join(fmi.file_name())
}

/// The FMU an importer loads for `fmi`: the file [`Fmi::env_var`] names, else [`built_fmu`].
pub fn fmu(fmi: Fmi) -> PathBuf {
    std::env::var_os(fmi.env_var())
        .map(PathBuf::from)
        .unwrap_or_else(|| built_fmu(fmi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_workspace_root_holds_the_workspace_manifest_and_this_crate() {
        let root = workspace_root();
        assert!(root.join("Cargo.toml").is_file(), "{}", root.display());
        assert!(
            root.join("fmu/description/src/paths.rs").is_file(),
            "{}",
            root.display()
        );
    }

    #[test]
    fn the_two_fmus_have_distinct_files_and_variables() {
        assert_ne!(Fmi::V2.file_name(), Fmi::V3.file_name());
        assert_ne!(Fmi::V2.env_var(), Fmi::V3.env_var());
        assert_eq!(built_fmu(Fmi::V3).parent(), Some(fmu_dir().as_path()));
    }
}
