//! [`FileGroup`]: several files that make one output (`convert -o X.raw` with its `X.nhdr`,
//! `animate -o frames/%04d.png`, `view --pages DIR` with its `-o` screen), checked before any
//! work and renamed into place only when every one of them is complete.
//!
//! Each member is an [`AtomicFile`] (a temporary beside its target). [`FileGroup::commit`]
//! flushes every member first, checks again that no target became a directory, and then
//! renames them all under one hold of the interrupt lock ([`interrupt::rename_all_into_place`]),
//! so a SIGINT/SIGTERM comes before the first rename or after the last. A failure before the
//! renames (an error, a frame of another size, a signal, a full disk) leaves every previous
//! file as it was and removes every temporary (a member dropped uncommitted removes its own).
//! Only a rename refused by the operating system after the checks could leave the group half
//! replaced; the error then says how many files were already replaced.

use std::path::{Path, PathBuf};

use anyhow::bail;

use super::atomic::AtomicFile;
use super::interrupt;

/// The members of one multi-file output, in the order they were added.
#[derive(Default)]
pub struct FileGroup {
    files: Vec<AtomicFile>,
}

/// Whether [`FileGroup::check_targets`] accepts a folder that does not exist yet (numbered
/// frames create theirs, `frames/%04d.png`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Folders {
    /// Every target's folder must exist.
    MustExist,
    /// A missing folder is created later: its nearest existing ancestor must be a folder.
    MayBeCreated,
}

impl FileGroup {
    /// An empty group.
    pub fn new() -> Self {
        Self::default()
    }

    /// Check every target before any work: not a directory, its folder exists (or, with
    /// [`Folders::MayBeCreated`], can be created), no target named twice.
    pub fn check_targets(paths: &[PathBuf], folders: Folders) -> anyhow::Result<()> {
        let mut seen = std::collections::HashSet::with_capacity(paths.len());
        for p in paths {
            if p.is_dir() {
                bail!("{}: is a directory, not an output file", p.display());
            }
            let parent = folder_of(p);
            if !parent.is_dir() {
                let creatable = folders == Folders::MayBeCreated
                    && parent
                        .ancestors()
                        .map(|a| {
                            if a.as_os_str().is_empty() {
                                Path::new(".")
                            } else {
                                a
                            }
                        })
                        .find(|a| a.exists())
                        .is_some_and(Path::is_dir);
                if !creatable {
                    bail!(
                        "{}: the folder {} does not exist",
                        p.display(),
                        parent.display()
                    );
                }
            }
            if !seen.insert(p.as_path()) {
                bail!("{}: named twice among the outputs", p.display());
            }
        }
        Ok(())
    }

    /// Check a folder of numbered pages (`view --pages`, `term --snapshots`) before any work,
    /// when the number of pages is not known yet: the folder is not a file, and no existing
    /// `page-*.png` in it is anything but a regular file (a directory there would refuse the
    /// rename at the end).
    pub fn check_page_folder(dir: &Path) -> anyhow::Result<()> {
        if dir.exists() && !dir.is_dir() {
            bail!(
                "{}: is not a folder (the pages go in a folder)",
                dir.display()
            );
        }
        let Ok(entries) = std::fs::read_dir(dir) else {
            return Ok(());
        };
        for entry in entries.flatten() {
            let name = entry.file_name();
            let name = name.to_string_lossy();
            if name.starts_with("page-")
                && name.ends_with(".png")
                && entry.file_type().is_ok_and(|t| !t.is_file())
            {
                bail!(
                    "{}: is not a regular file, so no page can replace it",
                    entry.path().display()
                );
            }
        }
        Ok(())
    }

    /// Start the member that will become `path` (its temporary file is created now) and
    /// return it to be written.
    pub fn add(&mut self, path: &Path) -> anyhow::Result<&mut AtomicFile> {
        self.push(AtomicFile::create(path)?);
        Ok(self.files.last_mut().expect("just pushed"))
    }

    /// Add a member written elsewhere (e.g. a frame encoded on another core).
    pub fn push(&mut self, file: AtomicFile) {
        self.files.push(file);
    }

    /// Flush every member, check the targets again, then rename them all into place (module
    /// docs). Any failure before the renames removes every temporary and keeps every
    /// previous file.
    pub fn commit(mut self) -> anyhow::Result<()> {
        for f in &mut self.files {
            f.finish_writing()?;
        }
        let targets: Vec<PathBuf> = self
            .files
            .iter()
            .map(|f| f.final_path().to_path_buf())
            .collect();
        Self::check_targets(&targets, Folders::MustExist)?;
        let pairs: Vec<(&Path, &Path)> = self
            .files
            .iter()
            .map(|f| (f.temp_path(), f.final_path()))
            .collect();
        if let Err((n, e)) = interrupt::rename_all_into_place(&pairs) {
            // the first n are in place; the rest are removed when the group drops
            return Err(anyhow::Error::new(e).context(format!(
                "cannot write {} ({n} of the {} files of the output were already replaced)",
                targets[n].display(),
                targets.len()
            )));
        }
        Ok(())
    }
}

/// The folder a path is in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::scratch;
    use std::fs;
    use std::io::Write;

    #[test]
    fn nothing_is_replaced_until_every_member_is_complete() {
        let dir = scratch("group");
        let paths: Vec<PathBuf> = (0..3).map(|n| dir.join(format!("f{n}.png"))).collect();
        for p in &paths {
            fs::write(p, b"old").unwrap();
        }
        {
            let mut g = FileGroup::new();
            for p in &paths[..2] {
                g.add(p).unwrap().write_all(b"new").unwrap();
            }
            // the run fails before the third frame: dropped uncommitted
        }
        for p in &paths {
            assert_eq!(fs::read(p).unwrap(), b"old");
        }
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 3, "no temporary left");
        let mut g = FileGroup::new();
        for p in &paths {
            g.add(p).unwrap().write_all(b"new").unwrap();
        }
        g.commit().unwrap();
        for p in &paths {
            assert_eq!(fs::read(p).unwrap(), b"new");
        }
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 3);
    }

    #[test]
    fn a_target_that_became_a_directory_stops_the_commit_before_any_rename() {
        let dir = scratch("group-late");
        let (a, b) = (dir.join("a.raw"), dir.join("a.nhdr"));
        fs::write(&a, b"old").unwrap();
        let mut g = FileGroup::new();
        g.add(&a).unwrap().write_all(b"new").unwrap();
        g.add(&b).unwrap().write_all(b"new").unwrap();
        fs::create_dir(&b).unwrap();
        let e = format!("{:#}", g.commit().unwrap_err());
        assert!(e.contains("a.nhdr: is a directory"), "{e}");
        assert_eq!(fs::read(&a).unwrap(), b"old");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 2, "no temporary left");
    }

    #[test]
    fn targets_are_checked_before_work() {
        let dir = scratch("group-check");
        fs::create_dir(dir.join("f1.png")).unwrap();
        let paths: Vec<PathBuf> = (0..3).map(|n| dir.join(format!("f{n}.png"))).collect();
        let e = FileGroup::check_targets(&paths, Folders::MustExist)
            .unwrap_err()
            .to_string();
        assert!(e.contains("f1.png: is a directory"), "{e}");
        let twice = vec![dir.join("a.png"), dir.join("a.png")];
        assert!(FileGroup::check_targets(&twice, Folders::MustExist).is_err());
        let deep = [dir.join("no/such/a.png")];
        assert!(FileGroup::check_targets(&deep, Folders::MustExist).is_err());
        FileGroup::check_targets(&deep, Folders::MayBeCreated).unwrap();
        fs::write(dir.join("file"), b"x").unwrap();
        let under_a_file = [dir.join("file/sub/a.png")];
        assert!(FileGroup::check_targets(&under_a_file, Folders::MayBeCreated).is_err());
    }

    #[test]
    fn a_page_folder_with_a_directory_for_a_page_is_refused() {
        let dir = scratch("group-pages");
        FileGroup::check_page_folder(&dir.join("new")).unwrap();
        fs::write(dir.join("page-0001.png"), b"old").unwrap();
        FileGroup::check_page_folder(&dir).unwrap();
        fs::create_dir(dir.join("page-0002.png")).unwrap();
        let e = FileGroup::check_page_folder(&dir).unwrap_err().to_string();
        assert!(e.contains("page-0002.png"), "{e}");
        assert!(FileGroup::check_page_folder(&dir.join("page-0001.png")).is_err());
    }
}
