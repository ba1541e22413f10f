//! Inputs the CLI reads itself (`.tek` streams, frames): [`read_file`] refuses a FIFO or a
//! device before opening it (a FIFO blocks until a writer comes, `/dev/zero` never ends; `-`
//! stays the way to read standard input where a verb takes it).
//!
//! "The output would overwrite an input": an output path is compared with every input of the
//! run (volume, grid and `--q`/`--function`, obstacle masks, frames, streams) by resolved path
//! (symbolic links and `.`/`..` resolved, so `-o ./in.raw` and a link to the input are caught)
//! and by file identity (device + inode, so a hard link is caught too), before any work.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

/// Read a whole input file, refusing anything but a regular file first (module docs).
pub fn read_file(path: &Path) -> anyhow::Result<Vec<u8>> {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        bail!(
            "cannot read {}: {}",
            path.display(),
            formats::input_file::not_regular()
        );
    }
    std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))
}

/// The resolved form of a path that may not exist yet: its folder resolved, its name kept.
fn resolved(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let name = path.file_name()?;
    let parent = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(parent.canonicalize().ok()?.join(name))
}

#[cfg(unix)]
fn identity(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn identity(_path: &Path) -> Option<(u64, u64)> {
    None
}

/// True when `output` names the same file as `input` (module docs).
pub fn same_file(output: &Path, input: &Path) -> bool {
    if let (Some(a), Some(b)) = (identity(output), identity(input))
        && a == b
    {
        return true;
    }
    matches!((resolved(output), resolved(input)), (Some(a), Some(b)) if a == b)
}

/// Refuse `outputs` that name any of `inputs` (`-`, standard input or output, is never a
/// file). The message names both paths.
pub fn check_not_inputs(outputs: &[&Path], inputs: &[&Path]) -> anyhow::Result<()> {
    for out in outputs.iter().filter(|p| p.as_os_str() != "-") {
        if let Some(input) = inputs
            .iter()
            .filter(|p| p.as_os_str() != "-")
            .find(|input| same_file(out, input))
        {
            if out == input {
                bail!("{}: the output would overwrite the input", out.display());
            }
            bail!(
                "{}: the output would overwrite the input {}",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::scratch;

    #[test]
    fn spellings_links_and_hard_links_of_an_input_are_caught() {
        let dir = scratch("inputs");
        let input = dir.join("in.raw");
        std::fs::write(&input, b"data").unwrap();
        let dotted = dir.join(".").join("in.raw");
        let up = dir.join("sub").join("..").join("in.raw");
        std::fs::create_dir(dir.join("sub")).unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink(&input, dir.join("link.raw")).unwrap();
        std::fs::hard_link(&input, dir.join("hard.raw")).unwrap();
        for out in [dotted, up, dir.join("hard.raw")] {
            let e = check_not_inputs(&[&out], &[&input])
                .unwrap_err()
                .to_string();
            assert!(e.contains("would overwrite the input"), "{e}");
        }
        #[cfg(unix)]
        assert!(check_not_inputs(&[&dir.join("link.raw")], &[&input]).is_err());
        // a new file, another file and standard output are fine
        std::fs::write(dir.join("other.raw"), b"x").unwrap();
        check_not_inputs(
            &[&dir.join("new.raw"), &dir.join("other.raw"), Path::new("-")],
            &[&input, Path::new("-")],
        )
        .unwrap();
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn devices_are_refused_before_reading() {
        let e = read_file(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(
            e.starts_with("cannot read /dev/zero: not a regular file"),
            "{e}"
        );
    }
}
