//! Writing outputs so that nothing is lost: into a temporary file beside the
//! target, renamed into place only once complete.

use std::ffi::OsString;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::CliError;

/// The folder `path` goes into, which must exist and be a folder.
fn check_folder(path: &Path) -> Result<PathBuf, CliError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        let why = if dir.exists() {
            format!("{} is not a folder", dir.display())
        } else {
            format!("the folder {} does not exist", dir.display())
        };
        return Err(CliError::io(path, format!("cannot write: {why}")));
    }
    Ok(dir)
}

/// Where an output really goes and its temporary beside it.
struct Beside {
    /// The file renamed over: the target, or what a symlink target points to
    /// (so the link stays a link and its file is replaced).
    dest: PathBuf,
    /// `.NAME.tmp-PID` in the same folder, built from the raw name so a
    /// non-UTF-8 name keeps its bytes.
    tmp: PathBuf,
}

/// Checks that `path` can be an output: its folder exists and is a folder,
/// and it is not itself a folder or a device; resolves a symlink.
fn temp_beside(path: &Path) -> Result<Beside, CliError> {
    let cannot = |why: String| CliError::io(path, format!("cannot write: {why}"));
    let mut dest = path.to_path_buf();
    if let Ok(meta) = fs::symlink_metadata(path) {
        if meta.file_type().is_symlink() {
            if let Ok(real) = fs::canonicalize(path) {
                dest = real;
            }
        }
        match fs::metadata(&dest) {
            Ok(m) if m.is_dir() => return Err(cannot("it is a folder; name a file".into())),
            Ok(m) if !m.is_file() => return Err(cannot("it is not a regular file".into())),
            _ => {}
        }
    }
    let dir = check_folder(&dest).map_err(|mut e| {
        e.path = Some(path.display().to_string());
        e
    })?;
    let name = dest
        .file_name()
        .ok_or_else(|| cannot("the path names no file".into()))?;
    let mut tmp = OsString::from(".");
    tmp.push(name);
    tmp.push(format!(".tmp-{}", std::process::id()));
    Ok(Beside {
        tmp: dir.join(tmp),
        dest,
    })
}

/// Creates the temporary file, replacing a stale one of the same name (from
/// a killed run with the same process id) without following it if it is a
/// link; with the permissions of the file it will replace, if any.
fn create_temp(b: &Beside) -> std::io::Result<fs::File> {
    let open = || {
        fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&b.tmp)
    };
    let f = match open() {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            fs::remove_file(&b.tmp)?;
            open()?
        }
        r => r?,
    };
    if let Ok(m) = fs::metadata(&b.dest) {
        let _ = f.set_permissions(m.permissions());
    }
    Ok(f)
}

/// The output format asked for: `--format` if given, else the output's
/// extension, lower-cased (`None` when there is neither). Standard output
/// (`-`) has no extension, so it needs `--format`; the error lists `choices`.
pub fn format_name(
    path: &Path,
    format: Option<&str>,
    choices: &str,
) -> Result<Option<String>, CliError> {
    if format.is_none() && is_stdio(path) {
        return Err(CliError::usage(format!(
            "-o - writes to standard output; say in which format with --format {choices}"
        )));
    }
    let ext = path.extension().and_then(|e| e.to_str());
    Ok(format.or(ext).map(str::to_ascii_lowercase))
}

/// Whether a path is `-`: standard input as an input, standard output as
/// an output.
pub fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Writes `bytes` to standard output, whole, and flushes it.
pub fn write_stdout(bytes: &[u8]) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(bytes).and_then(|_| out.flush()).map_err(|e| {
        CliError::io(
            Path::new("-"),
            format!("cannot write to standard output: {e}"),
        )
    })
}

/// Writes `bytes` to `path` atomically: on any failure the previous file (if
/// any) is untouched and no temporary file is left behind. `-` is standard
/// output.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    if is_stdio(path) {
        return write_stdout(bytes);
    }
    let b = temp_beside(path)?;
    let mut created = false;
    let result = (|| {
        let mut f = create_temp(&b)?;
        created = true;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&b.tmp, &b.dest)
    })();
    if let Err(e) = result {
        if created {
            let _ = fs::remove_file(&b.tmp);
        }
        return Err(CliError::io(path, format!("cannot write: {e}")));
    }
    Ok(())
}

/// Encodes a rendered canvas as PNG in memory: grey when its pixels are
/// (see [`encode_png`]).
pub fn pixmap_png(pixmap: &tiny_skia::Pixmap) -> Result<Vec<u8>, CliError> {
    let mut out = Vec::new();
    linemorph::render::paint::encode_png(pixmap, false, &mut out)
        .map_err(|e| CliError::internal(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

/// Encodes an RGB image as PNG in memory.
pub fn png_bytes(img: &image::RgbImage) -> Result<Vec<u8>, CliError> {
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .map_err(|e| CliError::internal(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

/// Refuses an output path that names one of the inputs, so a typo cannot
/// overwrite a photo; and one whose folder is missing or not a folder, so
/// that a command writing several outputs fails before it writes any.
pub fn check_not_input(output: &Path, inputs: &[&Path]) -> Result<(), CliError> {
    if is_stdio(output) {
        return Ok(());
    }
    check_folder(output)?;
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
    dest: PathBuf,
    tmp: PathBuf,
    file: Option<fs::File>,
    committed: bool,
}

impl AtomicFile {
    /// Creates the temporary file beside `target`.
    pub fn create(target: &Path) -> Result<AtomicFile, CliError> {
        let b = temp_beside(target)?;
        let file =
            create_temp(&b).map_err(|e| CliError::io(target, format!("cannot write: {e}")))?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            dest: b.dest,
            tmp: b.tmp,
            file: Some(file),
            committed: false,
        })
    }

    /// The open temporary file.
    pub fn file(&mut self) -> &mut fs::File {
        self.file.as_mut().expect("open until committed")
    }

    /// Flushes the file and renames it over the target.
    pub fn commit(mut self) -> Result<(), CliError> {
        // On any failure here `self` drops with the temporary still
        // uncommitted, and Drop removes it.
        let f = self.file.as_ref().expect("open until committed");
        f.sync_all()
            .map_err(|e| CliError::io(&self.target, format!("cannot write: {e}")))?;
        self.file = None;
        fs::rename(&self.tmp, &self.dest)
            .map_err(|e| CliError::io(&self.target, format!("cannot write: {e}")))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.committed {
            self.file = None;
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Several outputs of one command, written as one: each is written whole to
/// its temporary beside its target, and only when every one is complete and
/// flushed to disk are they renamed into place, one after the other (a
/// folder of frames first, see [`add_folder`](Staged::add_folder)). A
/// failure while writing any of them (a full disk, a bad folder) leaves
/// every target as it was; only a rename failing after an earlier one
/// succeeded (in practice, never: the folders were written to a moment
/// before) would leave the outputs from two runs.
#[derive(Default)]
pub struct Staged {
    files: Vec<AtomicFile>,
    /// A folder of frames, moved into place after every file is on disk.
    folder: Option<FrameFolder>,
    /// What goes to standard output (`-`), written after the files.
    stdout: Option<Vec<u8>>,
}

impl Staged {
    /// Writes `bytes` to a temporary beside `path`, to be renamed over it by
    /// [`commit`](Staged::commit).
    pub fn add(&mut self, path: &Path, bytes: &[u8]) -> Result<(), CliError> {
        if is_stdio(path) {
            if self.stdout.is_some() {
                return Err(CliError::usage(
                    "two outputs name standard output (-); give one of them a file".into(),
                ));
            }
            self.stdout = Some(bytes.to_vec());
            return Ok(());
        }
        // Two temporaries for one target would share a name.
        if self
            .files
            .iter()
            .any(|f| resolve(&f.target) == resolve(path))
        {
            return Err(CliError::usage_at(
                path,
                "two outputs name the same file; give each its own name".into(),
            ));
        }
        let mut f = AtomicFile::create(path)?;
        f.file()
            .write_all(bytes)
            .map_err(|e| CliError::io(path, format!("cannot write: {e}")))?;
        self.add_file(f);
        Ok(())
    }

    /// Takes an output written by the caller (a streamed GIF).
    pub fn add_file(&mut self, f: AtomicFile) {
        self.files.push(f);
    }

    /// Takes a folder of frames, written whole: it goes into place with the
    /// files.
    pub fn add_folder(&mut self, folder: FrameFolder) {
        self.folder = Some(folder);
    }

    /// Flushes every file to disk, then moves the frame folder and renames
    /// each file into place.
    pub fn commit(mut self) -> Result<(), CliError> {
        for f in &mut self.files {
            let target = f.target.clone();
            f.file()
                .sync_all()
                .map_err(|e| CliError::io(&target, format!("cannot write: {e}")))?;
        }
        if let Some(folder) = self.folder.take() {
            folder.commit()?;
        }
        for f in self.files.drain(..) {
            f.commit()?;
        }
        match self.stdout.take() {
            Some(bytes) => write_stdout(&bytes),
            None => Ok(()),
        }
    }
}

/// Refuses two outputs of one command that name the same file, however
/// spelt (`out.svg`, `./out.svg`, a link to it), whether or not it exists
/// yet.
pub fn check_distinct(outputs: &[&Path]) -> Result<(), CliError> {
    let resolved: Vec<PathBuf> = outputs.iter().map(|p| resolve(p)).collect();
    for (i, a) in resolved.iter().enumerate() {
        for (j, b) in resolved.iter().enumerate().skip(i + 1) {
            if a == b {
                return Err(CliError::usage_at(
                    outputs[j],
                    "two outputs name the same file; give each its own name".into(),
                ));
            }
        }
    }
    Ok(())
}

/// The file a path names: canonical when it exists, else its canonical
/// folder joined with its name (a file to be created does not canonicalize,
/// but its folder does). Falls back to the path as given.
fn resolve(path: &Path) -> PathBuf {
    if let Ok(p) = fs::canonicalize(path) {
        return p;
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (fs::canonicalize(dir), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => path.to_path_buf(),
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
            if target.exists() {
                return Err(CliError::io(
                    target,
                    "cannot write: it exists and is not a folder".into(),
                ));
            }
            let parent = check_folder(target)?;
            let name = target.file_name().ok_or_else(|| {
                CliError::io(target, "cannot write: the path names no folder".into())
            })?;
            let mut tmp = OsString::from(".");
            tmp.push(name);
            tmp.push(format!(".tmp-{}", std::process::id()));
            parent.join(tmp)
        };
        // A stale temporary of a killed run with the same process id goes
        // first (a link is removed, not followed).
        let _ = fs::remove_dir_all(&tmp);
        let _ = fs::remove_file(&tmp);
        fs::create_dir(&tmp)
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
        assert!(write_atomic(&dir.join("a.txt/x.txt"), b"x").is_err());
        assert!(
            write_atomic(&dir, b"x").is_err(),
            "a folder is not replaced"
        );
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_symlinked_output_replaces_the_file_it_points_to() {
        let dir = std::env::temp_dir().join(format!("linemorph-link-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let real = dir.join("real.svg");
        fs::write(&real, b"old").unwrap();
        let link = dir.join("link.svg");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read(&real).unwrap(), b"new");
        // A stale temporary is replaced, not appended to or followed.
        let stale = dir.join(format!(".real.svg.tmp-{}", std::process::id()));
        fs::write(&stale, b"stale stale stale").unwrap();
        write_atomic(&real, b"newer").unwrap();
        assert_eq!(fs::read(&real).unwrap(), b"newer");
        assert!(!stale.exists());
        assert!(write_atomic(Path::new("/dev/null"), b"x").is_err());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_uncommitted_file_leaves_nothing() {
        let dir =
            std::env::temp_dir().join(format!("linemorph-uncommitted-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("a.gif");
        fs::write(&target, b"before").unwrap();
        {
            let mut f = AtomicFile::create(&target).unwrap();
            f.file().write_all(b"half").unwrap();
        }
        {
            let frames = FrameFolder::create(&dir.join("frames")).unwrap();
            frames.write("frame_000.png", b"x").unwrap();
        }
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["a.gif"]);
        assert_eq!(fs::read(&target).unwrap(), b"before");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn staged_frames_and_file_go_into_place_together_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("linemorph-staged-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let (json, frames) = (dir.join("c.json"), dir.join("frames"));
        let stage = || {
            let mut staged = Staged::default();
            staged.add(&json, b"[]").unwrap();
            let folder = FrameFolder::create(&frames).unwrap();
            folder.write("frame_0.png", b"x").unwrap();
            staged.add_folder(folder);
            staged
        };
        // Dropped before the commit (a later step failed): neither is there.
        drop(stage());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
        stage().commit().unwrap();
        assert_eq!(fs::read(&json).unwrap(), b"[]");
        assert_eq!(fs::read(frames.join("frame_0.png")).unwrap(), b"x");
        fs::remove_dir_all(&dir).unwrap();
    }
}
