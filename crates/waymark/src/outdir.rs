//! Output folders a command owns: it records the files it writes in a manifest
//! (`.waymark-files`, one relative path a line) and, on its next run into the same folder,
//! removes the files of the last manifest that it did not write again. It never removes a file
//! it did not write, and never follows a path out of its folder.

use std::collections::BTreeSet;
use std::io;
use std::path::{Component, Path, PathBuf};

/// The manifest's name in an owned folder.
pub const MANIFEST: &str = ".waymark-files";

/// Why an output folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    /// The path exists and is not a folder (bad input: the user named a file).
    #[error("--out {0}: expected a folder, and this is an existing file")]
    NotAFolder(PathBuf),
    /// The folder cannot be created or read.
    #[error("cannot use {path} as the output folder: {source}")]
    Io {
        /// The folder.
        path: PathBuf,
        /// What failed.
        source: io::Error,
    },
}

/// An output folder owned by one command (module docs).
#[derive(Debug)]
pub struct OwnedDir {
    root: PathBuf,
    previous: BTreeSet<PathBuf>,
    written: BTreeSet<PathBuf>,
}

/// A relative path that stays inside its folder (no root, no `..`).
fn inside(path: &Path) -> bool {
    path.components().all(|c| matches!(c, Component::Normal(_)))
}

impl OwnedDir {
    /// Opens (creating it) the folder `root`, reading the manifest of its last run.
    pub fn open(root: &Path) -> Result<Self, OutDirError> {
        if root.exists() && !root.is_dir() {
            return Err(OutDirError::NotAFolder(root.to_path_buf()));
        }
        let io_error = |source| OutDirError::Io { path: root.to_path_buf(), source };
        std::fs::create_dir_all(root).map_err(io_error)?;
        let previous = match std::fs::read_to_string(root.join(MANIFEST)) {
            Ok(text) => text.lines().map(PathBuf::from).filter(|p| inside(p)).collect(),
            Err(e) if e.kind() == io::ErrorKind::NotFound => BTreeSet::new(),
            Err(e) => return Err(io_error(e)),
        };
        Ok(Self { root: root.to_path_buf(), previous, written: BTreeSet::new() })
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Writes `contents` to `relative` inside the folder (creating its parents) and records it:
    /// whole or not at all, through a temporary file renamed into place (so a symlink there is
    /// replaced, never followed).
    pub fn write(&mut self, relative: &str, contents: &str) -> io::Result<()> {
        let path = self.root.join(relative);
        let parent = path.parent().unwrap_or(&self.root).to_path_buf();
        std::fs::create_dir_all(&parent)?;
        let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let temporary = parent.join(format!(".{name}.partial"));
        std::fs::write(&temporary, contents)?;
        std::fs::rename(&temporary, &path)?;
        self.record([path]);
        Ok(())
    }

    /// Moves a finished file written elsewhere in the folder (a stream's temporary file) to
    /// `relative`, replacing what is there (a symlink itself, never its target), and records it.
    pub fn adopt(&mut self, written: &Path, relative: &str) -> io::Result<()> {
        let path = self.root.join(relative);
        std::fs::rename(written, &path)?;
        self.record([path]);
        Ok(())
    }

    /// Records files written by others (plots) at these paths inside the folder.
    pub fn record(&mut self, paths: impl IntoIterator<Item = PathBuf>) {
        for path in paths {
            if let Ok(relative) = path.strip_prefix(&self.root) {
                if inside(relative) {
                    self.written.insert(relative.to_path_buf());
                }
            }
        }
    }

    /// Removes the last run's files that this run did not write, and writes the manifest.
    pub fn finish(self) -> io::Result<()> {
        for stale in self.previous.difference(&self.written) {
            match std::fs::remove_file(self.root.join(stale)) {
                Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
                _ => {}
            }
        }
        let mut manifest = String::new();
        for path in &self.written {
            manifest.push_str(&path.to_string_lossy());
            manifest.push('\n');
        }
        std::fs::write(self.root.join(MANIFEST), manifest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_run_removes_only_its_own_stale_files() {
        let root = std::env::temp_dir().join(format!("waymark-outdir-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let mut first = OwnedDir::open(&root).unwrap();
        first.write("a.txt", "a").unwrap();
        first.write("sub/b.txt", "b").unwrap();
        first.finish().unwrap();
        std::fs::write(root.join("mine.txt"), "the user's").unwrap();
        let mut second = OwnedDir::open(&root).unwrap();
        second.write("a.txt", "a again").unwrap();
        second.finish().unwrap();
        assert!(root.join("a.txt").exists());
        assert!(!root.join("sub/b.txt").exists(), "stale: written last time, not this time");
        assert!(root.join("mine.txt").exists(), "never written by a command: kept");
        assert_eq!(std::fs::read_to_string(root.join(MANIFEST)).unwrap(), "a.txt\n");
        // A manifest that names a path outside the folder is not followed.
        std::fs::write(root.join(MANIFEST), "../outside.txt\n/etc/passwd\n").unwrap();
        let dir = OwnedDir::open(&root).unwrap();
        assert!(dir.previous.is_empty());
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn an_existing_file_is_not_a_folder() {
        let file = std::env::temp_dir().join(format!("waymark-outdir-file-{}", std::process::id()));
        std::fs::write(&file, "x").unwrap();
        assert!(matches!(OwnedDir::open(&file), Err(OutDirError::NotAFolder(_))));
        std::fs::remove_file(&file).unwrap();
    }
}
