//! Every file the CLI writes goes through here, so that no file is ever lost.
//!
//! A file is written to a temporary beside it (`.NAME.dscr-tmp-PID`, in the same folder so
//! that the rename cannot cross file systems) and renamed into place only when the command
//! has finished it ([`AtomicFile::commit`]): a command that stops on an error leaves an
//! existing file as it was, and no temporary behind (dropping an uncommitted file removes it).
//! Ctrl-C and `kill` are covered too: every live temporary is in a process-wide registry,
//! and the first SIGINT or SIGTERM removes them all before the process exits with the
//! conventional status (130 or 143).
//!
//! `track` streams instead ([`Output::live`]): a live reader of its output file must see each
//! line when it is answered.

use std::fs::{self, File, Metadata, OpenOptions};
use std::io::{self, BufWriter, StdoutLock, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, Once};

use anyhow::{Context, Result, bail};

/// The temporaries not yet renamed into place or removed.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The registry, also after a thread panicked while holding it (the list stays valid).
fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Adds `temp` to the registry before it is created, so that no signal can fall between its
/// creation and its registration.
fn register(temp: &Path) {
    handle_signals();
    live().push(temp.to_path_buf());
}

/// From now on, SIGINT and SIGTERM remove every live temporary and end the process with
/// 128 + the signal's number (130, 143). The binary calls it first, so that every command
/// ends the same way on a signal; a temporary's registration calls it too.
pub fn handle_signals() {
    static HANDLER: Once = Once::new();
    HANDLER.call_once(install_signal_handler);
}

fn deregister(temp: &Path) {
    let mut live = live();
    if let Some(k) = live.iter().position(|p| p == temp) {
        live.swap_remove(k);
    }
}

/// A thread that waits for SIGINT or SIGTERM, removes every live temporary and exits with
/// 128 + the signal's number. It holds the registry until the process ends, so a temporary
/// registered meanwhile is never created. Being a plain thread (not code in the signal
/// handler itself), it may take the lock and remove files.
#[cfg(unix)]
fn install_signal_handler() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    // Without the handler a signal would leave a temporary behind, but everything else
    // still works; there is nothing better to do than go on.
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    let spawned = std::thread::Builder::new()
        .name("dscr-signals".to_owned())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                let live = live();
                for temp in live.iter() {
                    let _ = fs::remove_file(temp);
                }
                std::process::exit(128 + signal);
            }
        });
    drop(spawned);
}

#[cfg(not(unix))]
fn install_signal_handler() {}

/// An output file written to a temporary beside it and renamed into place by
/// [`commit`](Self::commit); dropped without a commit, the temporary is removed and the file
/// left as it was.
pub struct AtomicFile {
    /// The file to replace (a symbolic link's target, so that the link stays a link).
    target: PathBuf,
    /// None when `target` is not a regular file (`/dev/null`, a named pipe): that is
    /// written in place, as renaming over it would replace the device or pipe itself.
    temp: Option<PathBuf>,
    writer: BufWriter<File>,
    committed: bool,
}

impl AtomicFile {
    /// Starts writing `path`: creates its temporary. Fails at once when `path` is a folder,
    /// an existing file that may not be written, or in a folder that does not exist or may
    /// not be written, before any work is done for it.
    pub fn create(path: &Path) -> Result<Self> {
        let target = match fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => {
                fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
            }
            _ => path.to_path_buf(),
        };
        let Some(name) = target.file_name() else {
            bail!("cannot write {}: not a file name", path.display());
        };
        let existing = fs::metadata(&target).ok();
        if let Some(meta) = &existing {
            if meta.is_dir() {
                bail!("cannot write {}: it is a folder", path.display());
            }
            if !meta.is_file() {
                let file = File::create(path)
                    .with_context(|| format!("cannot write output file {}", path.display()))?;
                return Ok(Self {
                    target: path.to_path_buf(),
                    temp: None,
                    writer: BufWriter::new(file),
                    committed: false,
                });
            }
            // Renaming over a file needs only the folder's permission; a file the user may
            // not write stays protected as it would be if it were written in place.
            OpenOptions::new()
                .write(true)
                .open(&target)
                .with_context(|| format!("cannot write output file {}", path.display()))?;
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let temp = dir.join(format!(
            ".{}.dscr-tmp-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        register(&temp);
        let file = match File::create(&temp) {
            Ok(f) => f,
            Err(e) => {
                deregister(&temp);
                return Err(e)
                    .with_context(|| format!("cannot create output file {}", path.display()));
            }
        };
        if let Some(meta) = existing {
            // The new file keeps the old one's permissions.
            let _ = file.set_permissions(meta.permissions());
        }
        Ok(Self {
            target,
            temp: Some(temp),
            writer: BufWriter::new(file),
            committed: false,
        })
    }

    /// Writes the rest, makes it durable, and renames the temporary into place.
    pub fn commit(mut self) -> Result<()> {
        let shown = self.target.display().to_string();
        self.writer
            .flush()
            .with_context(|| format!("cannot write {shown}"))?;
        if let Some(temp) = &self.temp {
            self.writer
                .get_ref()
                .sync_all()
                .with_context(|| format!("cannot write {shown}"))?;
            fs::rename(temp, &self.target)
                .with_context(|| format!("cannot write {shown}: renaming its temporary failed"))?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer.write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(temp) = &self.temp {
            if !self.committed {
                let _ = fs::remove_file(temp);
            }
            deregister(temp);
        }
    }
}

/// Writes all of `contents` to `path`, atomically.
pub fn write(path: &Path, contents: &[u8]) -> Result<()> {
    commit_with(AtomicFile::create(path)?, contents)
}

/// Writes `contents` to `file` and commits it.
pub fn commit_with(mut file: AtomicFile, contents: &[u8]) -> Result<()> {
    file.write_all(contents)
        .with_context(|| format!("cannot write {}", file.target.display()))?;
    file.commit()
}

/// Creates the folder `dir` (`flag` names its option in messages) and checks that files can
/// be written in it, before a command does the work whose results go there.
pub fn writable_dir(flag: &str, dir: &Path) -> Result<()> {
    fs::create_dir_all(dir)
        .with_context(|| format!("{flag} {}: cannot create the output folder", dir.display()))?;
    let probe = dir.join(format!(".dscr-tmp-{}", std::process::id()));
    register(&probe);
    let created = File::create(&probe);
    let _ = fs::remove_file(&probe);
    deregister(&probe);
    created.with_context(|| {
        format!(
            "{flag} {}: cannot write files in the output folder",
            dir.display()
        )
    })?;
    Ok(())
}

/// The output of a command: a file, or standard output for none or `-`.
pub enum Output {
    Stdout(BufWriter<StdoutLock<'static>>),
    File(AtomicFile),
    Live(LiveFile),
}

impl Output {
    /// Standard output, or `path` written atomically.
    pub fn create(path: Option<&Path>) -> Result<Self> {
        match path {
            Some(p) if p.as_os_str() != "-" => Ok(Self::File(AtomicFile::create(p)?)),
            _ => Ok(Self::stdout()),
        }
    }

    /// Standard output, or `path` written in place as the lines come, for a live stream.
    pub fn live(path: Option<&Path>) -> Result<Self> {
        match path {
            Some(p) if p.as_os_str() != "-" => Ok(Self::Live(LiveFile::open(p)?)),
            _ => Ok(Self::stdout()),
        }
    }

    fn stdout() -> Self {
        Self::Stdout(BufWriter::new(io::stdout().lock()))
    }

    /// Writes the rest; a file written atomically is renamed into place.
    pub fn finish(self) -> Result<()> {
        match self {
            Self::Stdout(mut w) => Ok(w.flush()?),
            Self::File(f) => f.commit(),
            Self::Live(mut f) => Ok(f.flush()?),
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Self::Stdout(w) => w.write(buf),
            Self::File(f) => f.write(buf),
            Self::Live(f) => f.write(buf),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Self::Stdout(w) => w.write_all(buf),
            Self::File(f) => f.write_all(buf),
            Self::Live(f) => f.write_all(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Self::Stdout(w) => w.flush(),
            Self::File(f) => f.flush(),
            Self::Live(f) => f.flush(),
        }
    }
}

/// A file written in place, opened (created or emptied) only when the first bytes are
/// written: a stream that stops before its first answer (a bad header, no input) leaves an
/// existing file as it was. Whether it can be written is checked when it is opened.
pub struct LiveFile {
    path: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl LiveFile {
    fn open(path: &Path) -> Result<Self> {
        match fs::metadata(path) {
            Ok(m) if m.is_dir() => bail!("cannot write {}: it is a folder", path.display()),
            // Opened without emptying it: only the permission is checked.
            Ok(_) => drop(
                OpenOptions::new()
                    .write(true)
                    .open(path)
                    .with_context(|| format!("cannot write output file {}", path.display()))?,
            ),
            Err(_) => {
                let dir = match path.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d,
                    _ => Path::new("."),
                };
                if !dir.is_dir() {
                    bail!(
                        "cannot create output file {}: the folder {} does not exist",
                        path.display(),
                        dir.display()
                    );
                }
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            writer: None,
        })
    }

    fn writer(&mut self) -> io::Result<&mut BufWriter<File>> {
        if self.writer.is_none() {
            let file = File::create(&self.path).map_err(|e| {
                io::Error::new(
                    e.kind(),
                    format!("cannot create output file {}: {e}", self.path.display()),
                )
            })?;
            self.writer = Some(BufWriter::new(file));
        }
        // Set just above when it was not.
        self.writer
            .as_mut()
            .ok_or_else(|| io::Error::other("no output file"))
    }
}

impl Write for LiveFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer()?.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer()?.write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.writer {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

/// Refuses an output that is the input file: the same path, a symbolic or hard link to it
/// (the same device and inode), or standard input or output redirected from or to it. The
/// command would otherwise replace (or, streaming, empty) the data it reads. Each file comes
/// with the option that names it in messages; `None` or `-` means standard input or output.
pub fn check_not_input(
    (input_flag, input): (&str, Option<&Path>),
    (output_flag, output): (&str, Option<&Path>),
) -> Result<()> {
    let input = input.filter(|p| p.as_os_str() != "-");
    let output = output.filter(|p| p.as_os_str() != "-");
    let input_meta = match input {
        Some(p) => fs::metadata(p).ok(),
        None => stdio_metadata(Stdio::In),
    };
    let output_meta = match output {
        Some(p) => fs::metadata(p).ok(),
        None => stdio_metadata(Stdio::Out),
    };
    let (Some(i), Some(o)) = (input_meta, output_meta) else {
        return Ok(());
    };
    if !(i.is_file() && o.is_file() && same_file(&i, &o)) {
        return Ok(());
    }
    let describe = |flag: &str, p: Option<&Path>, stdio: &str| match p {
        Some(p) => format!("{flag} {}", p.display()),
        None => format!("standard {stdio}"),
    };
    bail!(
        "{} and {} are the same file, so the output would replace the input: write it to \
         another file",
        describe(input_flag, input, "input"),
        describe(output_flag, output, "output"),
    )
}

enum Stdio {
    In,
    Out,
}

/// What standard input or output is, when that can be told.
#[cfg(unix)]
fn stdio_metadata(which: Stdio) -> Option<Metadata> {
    use std::os::fd::AsFd;
    let fd = match which {
        Stdio::In => io::stdin().as_fd().try_clone_to_owned(),
        Stdio::Out => io::stdout().as_fd().try_clone_to_owned(),
    };
    File::from(fd.ok()?).metadata().ok()
}

#[cfg(not(unix))]
fn stdio_metadata(_: Stdio) -> Option<Metadata> {
    None
}

#[cfg(unix)]
fn same_file(a: &Metadata, b: &Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}

/// Without device and inode numbers nothing can be told apart for sure.
#[cfg(not(unix))]
fn same_file(_: &Metadata, _: &Metadata) -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .expect("read dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_committed_file_replaces_the_old_one_and_a_dropped_one_leaves_it() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("out.csv");
        fs::write(&path, "old\n").expect("write");
        let mut file = AtomicFile::create(&path).expect("create");
        file.write_all(b"new\n").expect("write");
        assert_eq!(
            names(dir.path()),
            [
                format!(".out.csv.dscr-tmp-{}", std::process::id()),
                "out.csv".to_owned()
            ]
        );
        assert_eq!(fs::read_to_string(&path).expect("read"), "old\n");
        drop(file);
        assert_eq!(fs::read_to_string(&path).expect("read"), "old\n");
        assert_eq!(names(dir.path()), ["out.csv"]);
        let temp = dir
            .path()
            .join(format!(".out.csv.dscr-tmp-{}", std::process::id()));
        assert!(!live().contains(&temp));

        let mut file = AtomicFile::create(&path).expect("create");
        file.write_all(b"new\n").expect("write");
        file.commit().expect("commit");
        assert_eq!(fs::read_to_string(&path).expect("read"), "new\n");
        assert_eq!(names(dir.path()), ["out.csv"]);
    }

    /// A device is written in place: renaming over `/dev/null` would replace it.
    #[cfg(unix)]
    #[test]
    fn a_device_is_written_in_place() {
        write(Path::new("/dev/null"), b"gone\n").expect("write");
        let meta = fs::metadata("/dev/null").expect("/dev/null");
        assert!(!meta.is_file());
        let temp = format!("/dev/.null.dscr-tmp-{}", std::process::id());
        assert!(!Path::new(&temp).exists());
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_stays_a_link_to_the_new_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let real = dir.path().join("real.csv");
        let link = dir.path().join("link.csv");
        fs::write(&real, "old\n").expect("write");
        std::os::unix::fs::symlink(&real, &link).expect("symlink");
        write(&link, b"new\n").expect("write");
        assert!(
            fs::symlink_metadata(&link)
                .expect("link")
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read_to_string(&real).expect("read"), "new\n");
    }
}
