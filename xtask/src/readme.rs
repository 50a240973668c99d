//! `cargo xtask test`'s README check: every command in the README's `sh` blocks runs as written,
//! and then every `python` block, with the project's venv, in the repository root.
//!
//! `cargo …` lines run in the repository root, where the README says to run them; the others
//! (`isolator …`) in a scratch folder, with the `isolator` that the README's own
//! `cargo install --path cli` line put on the PATH (installed into the scratch folder, not
//! ~/.cargo, by `CARGO_INSTALL_ROOT`, and reusing this build's target directory). `cargo xtask
//! demo` and `cargo xtask test` are the two commands this check is part of, so they are left out.

use crate::{project_root, setup, target_dir};
use anyhow::{bail, Context, Result};
use std::process::Command;
use std::time::Instant;

/// Commands that are not run here, and why.
const NOT_RUN: [(&str, &str); 2] = [
    ("cargo xtask demo", "CI's own run"),
    ("cargo xtask test", "the run this check is part of"),
];

/// The commands of the README's ```sh blocks, in order, without their trailing comments.
pub fn commands(readme: &str) -> Vec<String> {
    blocks(readme, "sh")
        .iter()
        .flat_map(|block| block.lines())
        .map(str::trim)
        .filter(|line| !(line.is_empty() || line.starts_with('#')))
        .map(|line| match line.find(" #") {
            Some(i) => line[..i].trim_end().to_string(),
            None => line.to_string(),
        })
        .collect()
}

/// The README's ```python blocks, each as one program.
pub fn python_blocks(readme: &str) -> Vec<String> {
    blocks(readme, "python")
}

/// The bodies of the README's ````lang` blocks, in order (any fence ends a block).
fn blocks(readme: &str, lang: &str) -> Vec<String> {
    let opening = format!("```{lang}");
    let (mut block, mut out) = (None::<String>, vec![]);
    for line in readme.lines() {
        let trimmed = line.trim();
        match (&mut block, trimmed.starts_with("```")) {
            (None, true) if trimmed == opening => block = Some(String::new()),
            (Some(_), true) => out.extend(block.take()),
            (Some(body), false) => {
                body.push_str(line);
                body.push('\n');
            }
            _ => {}
        }
    }
    out
}

pub fn check() -> Result<()> {
    let readme = std::fs::read_to_string(project_root().join("README.md"))?;
    let scratch = target_dir().join("readme");
    let _ = std::fs::remove_dir_all(&scratch);
    let install = scratch.join("install");
    let work = scratch.join("work");
    std::fs::create_dir_all(&work)?;
    let path = setup::path_with_first(install.join("bin"))?;
    let commands = commands(&readme);
    if !commands.iter().any(|c| c.starts_with("cargo install")) {
        bail!("README.md no longer says how `isolator` gets on the PATH (a `cargo install` line)");
    }
    for command in &commands {
        if let Some((_, why)) = NOT_RUN.iter().find(|(c, _)| c == command) {
            eprintln!("README: not run here ({why}): {command}");
            continue;
        }
        let dir = if command.starts_with("cargo ") {
            project_root()
        } else {
            work.clone()
        };
        let t = Instant::now();
        let mut sh = Command::new("sh");
        sh.args(["-c", command])
            .current_dir(&dir)
            .env("PATH", &path)
            .env("CARGO_INSTALL_ROOT", &install)
            .env("CARGO_TARGET_DIR", target_dir());
        if command.starts_with("cargo install") {
            // The command as written, built as the checks' profile builds (Cargo.toml
            // `[profile.checks]`): what is checked is that it installs a working `isolator`.
            sh.env("CARGO_PROFILE_RELEASE_CODEGEN_UNITS", "16")
                .env("CARGO_PROFILE_RELEASE_LTO", "false");
        }
        let out = sh
            .output()
            .with_context(|| format!("cannot start sh for `{command}`"))?;
        eprintln!("README: {command} ({:.1} s)", t.elapsed().as_secs_f64());
        if !out.status.success() {
            let err = String::from_utf8_lossy(&out.stderr);
            let tail: Vec<&str> = err.lines().rev().take(15).collect();
            bail!(
                "README command `{command}` failed ({}) in {}:\n{}",
                out.status,
                dir.display(),
                tail.into_iter().rev().collect::<Vec<_>>().join("\n")
            );
        }
    }
    let python = setup::venv()?;
    for code in python_blocks(&readme) {
        let t = Instant::now();
        let out = Command::new(&python)
            .args(["-c", &code])
            .current_dir(project_root())
            .output()
            .context("cannot start the venv's python")?;
        let first = code
            .lines()
            .find(|l| !(l.trim().is_empty() || l.starts_with("import") || l.starts_with("from")))
            .unwrap_or("");
        eprintln!("README: python block `{first}` … ({:.1} s)", t.elapsed().as_secs_f64());
        if !out.status.success() {
            bail!(
                "README python block failed ({}):\n{code}\n{}",
                out.status,
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_come_from_sh_blocks_without_comments() {
        let md = "text\n```sh\ncargo xtask demo   # the demo\n# a comment\n\nisolator params\n```\n\
                  ```toml\nnot = \"a command\"\n```\n```sh\nisolator sweep --csv a.csv\n```\n";
        assert_eq!(
            commands(md),
            ["cargo xtask demo", "isolator params", "isolator sweep --csv a.csv"]
        );
    }

    #[test]
    fn python_blocks_are_whole_programs() {
        let md = "```sh\nisolator params\n```\n```python\nimport numpy\nprint(1)\n```\n```text\nno\n```\n";
        assert_eq!(python_blocks(md), ["import numpy\nprint(1)\n"]);
    }

    #[test]
    fn the_readme_installs_isolator_before_using_it() {
        let readme = std::fs::read_to_string(project_root().join("README.md")).unwrap();
        let c = commands(&readme);
        let install = c
            .iter()
            .position(|c| c.starts_with("cargo install --path cli"))
            .expect("install line");
        let first_use = c
            .iter()
            .position(|c| c.starts_with("isolator "))
            .expect("isolator used");
        assert!(install < first_use, "{c:?}");
    }
}
