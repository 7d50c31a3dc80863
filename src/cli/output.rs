//! Writing outputs so that nothing is lost: into a temporary file beside the
//! target, renamed into place only once complete.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::CliError;

/// Writes `bytes` to `path` atomically: on any failure the previous file (if
/// any) is untouched and no temporary file is left behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let err = |e: std::io::Error| CliError::io(path, format!("cannot write: {e}"));
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(CliError::io(
            path,
            format!("cannot write: the folder {} does not exist", dir.display()),
        ));
    }
    let name = path
        .file_name()
        .ok_or_else(|| CliError::io(path, "cannot write: the path names no file".into()))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

/// Encodes an RGB image as PNG in memory.
pub fn png_bytes(img: &image::RgbImage) -> Result<Vec<u8>, CliError> {
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .map_err(|e| CliError::internal(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

/// Refuses an output path that names one of the inputs, so a typo cannot
/// overwrite a photo.
pub fn check_not_input(output: &Path, inputs: &[&Path]) -> Result<(), CliError> {
    let out = fs::canonicalize(output).ok();
    for input in inputs {
        let same = match (&out, fs::canonicalize(input).ok()) {
            (Some(o), Some(i)) => *o == i,
            _ => output == *input,
        };
        if same {
            return Err(CliError::usage_at(
                output,
                "refusing to write an output over an input file".into(),
            ));
        }
    }
    Ok(())
}

/// A file being written beside its target: [`commit`](AtomicFile::commit)
/// renames it into place; dropping it uncommitted removes it, so a failure
/// part-way leaves the target as it was and no temporary behind.
pub struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    file: Option<fs::File>,
}

impl AtomicFile {
    /// Creates the temporary file beside `target`.
    pub fn create(target: &Path) -> Result<AtomicFile, CliError> {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = target
            .file_name()
            .ok_or_else(|| CliError::io(target, "cannot write: the path names no file".into()))?;
        let tmp = dir.join(format!(
            ".{}.tmp-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        let file = fs::File::create(&tmp)
            .map_err(|e| CliError::io(target, format!("cannot write: {e}")))?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            tmp,
            file: Some(file),
        })
    }

    /// The open temporary file.
    pub fn file(&mut self) -> &mut fs::File {
        self.file.as_mut().expect("open until committed")
    }

    /// Flushes the file and renames it over the target.
    pub fn commit(mut self) -> Result<(), CliError> {
        let f = self.file.take().expect("open until committed");
        let target = self.target.clone();
        f.sync_all()
            .map_err(|e| CliError::io(&target, format!("cannot write: {e}")))?;
        drop(f);
        fs::rename(&self.tmp, &self.target)
            .map_err(|e| CliError::io(&target, format!("cannot write: {e}")))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// A folder of frames being written: files go into a temporary folder
/// beside (or, for an existing target folder, inside) the target, and are
/// moved into place only when all are written; dropping it uncommitted
/// removes the temporary folder.
pub struct FrameFolder {
    target: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl FrameFolder {
    /// Prepares a frame folder for `target`.
    pub fn create(target: &Path) -> Result<FrameFolder, CliError> {
        let tmp = if target.is_dir() {
            target.join(format!(".frames.tmp-{}", std::process::id()))
        } else {
            let parent = match target.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            if !parent.is_dir() {
                return Err(CliError::io(
                    target,
                    format!(
                        "cannot write: the folder {} does not exist",
                        parent.display()
                    ),
                ));
            }
            let name = target
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            parent.join(format!(".{name}.tmp-{}", std::process::id()))
        };
        fs::create_dir_all(&tmp)
            .map_err(|e| CliError::io(target, format!("cannot create the folder: {e}")))?;
        Ok(FrameFolder {
            target: target.to_path_buf(),
            tmp,
            committed: false,
        })
    }

    /// Writes one file into the temporary folder.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), CliError> {
        fs::write(self.tmp.join(name), bytes)
            .map_err(|e| CliError::io(&self.target, format!("cannot write {name}: {e}")))
    }

    /// Moves the frames into place.
    pub fn commit(mut self) -> Result<(), CliError> {
        let err = |e: std::io::Error| CliError::io(&self.target, format!("cannot write: {e}"));
        if self.target.is_dir() {
            let mut names: Vec<PathBuf> = fs::read_dir(&self.tmp)
                .map_err(err)?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .collect();
            names.sort();
            for p in names {
                if let Some(n) = p.file_name() {
                    fs::rename(&p, self.target.join(n)).map_err(err)?;
                }
            }
            fs::remove_dir(&self.tmp).map_err(err)?;
        } else {
            fs::rename(&self.tmp, &self.target).map_err(err)?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for FrameFolder {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("linemorph-out-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        assert!(write_atomic(&dir.join("missing/x.txt"), b"x").is_err());
        fs::remove_dir_all(&dir).unwrap();
    }
}
