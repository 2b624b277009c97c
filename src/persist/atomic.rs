//! Replacing a file atomically: write a temporary file beside it, sync, rename over it.

use std::ffi::OsString;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::error::PersistError;

/// Numbers this process's temporary files, so concurrent saves never share one.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// How many temporary names to try before giving up (they only collide with leftovers).
const TEMP_ATTEMPTS: u32 = 64;

/// Replaces the file at `path` with what `write` writes, atomically: readers and later
/// loads see either the previous file, whole, or the new one, whole.
///
/// `write` fills a buffered temporary file `.NAME.PID-N.tmp` in the same directory, which
/// is then flushed, synced to disk and renamed over `path`; the directory is synced too
/// (best effort, on Unix) so the rename survives a power loss. If `write` fails or panics,
/// or any step fails, the temporary file is removed and `path` keeps its previous content.
/// A process killed before the rename leaves the previous file intact and, at worst, a
/// stale temporary file, which nothing reads and which may be deleted.
///
/// # Errors
/// [`PersistError::Io`] for a path without a file name or any failing file operation, or
/// whatever `write` returns.
pub fn replace_atomically<F>(path: impl AsRef<Path>, write: F) -> Result<(), PersistError>
where
    F: FnOnce(&mut dyn Write) -> Result<(), PersistError>,
{
    let path = path.as_ref();
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            "cache file path has no file name",
        )
    })?;
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let (temp, file) = create_temp_file(dir, name)?;
    let mut out = BufWriter::new(file);
    write(&mut out)?;
    let file = out.into_inner().map_err(io::IntoInnerError::into_error)?;
    file.sync_all()?;
    drop(file);
    fs::rename(&temp.path, path)?;
    temp.disarm();
    sync_directory(dir);
    Ok(())
}

/// A temporary file that is removed when dropped, unless disarmed after the rename.
struct TempFile {
    path: PathBuf,
    armed: bool,
}

impl TempFile {
    fn disarm(mut self) {
        self.armed = false;
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            // Best effort: the previous file is intact whatever happens here.
            let _ = fs::remove_file(&self.path);
        }
    }
}

fn create_temp_file(dir: &Path, name: &std::ffi::OsStr) -> io::Result<(TempFile, File)> {
    let pid = std::process::id();
    let mut last_error = None;
    for _ in 0..TEMP_ATTEMPTS {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let mut temp_name = OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{pid}-{n}.tmp"));
        let path = dir.join(temp_name);
        match OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(file) => return Ok((TempFile { path, armed: true }, file)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last_error = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last_error.unwrap_or_else(|| io::Error::other("no free temporary file name")))
}

/// Makes the rename durable: syncs the directory entry (Unix; elsewhere a no-op).
fn sync_directory(dir: &Path) {
    #[cfg(unix)]
    if let Ok(dir) = File::open(dir) {
        // Best effort: the new file is already in place; a failure only weakens durability
        // against a power loss.
        let _ = dir.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

#[cfg(test)]
mod tests {
    use std::fs;
    use std::io::{self, Write};
    use std::path::{Path, PathBuf};
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};

    use glam::Vec3;

    use super::*;
    use crate::persist::CacheFile;
    use crate::{Aabb, HemisphereEstimate, IrradianceCache, QueryPoint};

    /// A directory of its own under the system's temporary directory, removed on drop.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let dir =
                std::env::temp_dir().join(format!("irc-atomic-{}-{name}", std::process::id()));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            Self(dir)
        }

        fn file(&self, name: &str) -> PathBuf {
            self.0.join(name)
        }

        /// The names of the entries, sorted.
        fn entries(&self) -> Vec<String> {
            let mut names: Vec<String> = fs::read_dir(&self.0)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    /// A writer that fails once it has taken `left` bytes, like a full disk.
    struct FailAfter<W> {
        inner: W,
        left: usize,
    }

    impl<W: Write> Write for FailAfter<W> {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.left == 0 {
                return Err(io::Error::other("disk full (simulated)"));
            }
            let n = self.inner.write(&buf[..buf.len().min(self.left)])?;
            self.left -= n;
            Ok(n)
        }

        fn flush(&mut self) -> io::Result<()> {
            self.inner.flush()
        }
    }

    /// A cache file of `n` records.
    fn filled(n: usize) -> CacheFile {
        let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
            .build()
            .unwrap();
        for i in 0..n {
            let point = QueryPoint::new(Vec3::new(0.3 * i as f32, 5.0, 5.0), Vec3::Z);
            let estimate = HemisphereEstimate::uniform(Vec3::splat(0.5), 0.2);
            cache.insert(&point, &estimate).unwrap();
        }
        CacheFile::snapshot(&cache, 7)
    }

    fn encode(file: &CacheFile) -> Vec<u8> {
        let mut bytes = Vec::new();
        file.write_to(&mut bytes).unwrap();
        bytes
    }

    /// A saved file of 10 records at `dir/cache.irc`, its bytes, and a file of 30 to save over it.
    fn saved_file(dir: &TempDir) -> (PathBuf, Vec<u8>, CacheFile) {
        let path = dir.file("cache.irc");
        filled(10).save(&path).unwrap();
        (path.clone(), fs::read(&path).unwrap(), filled(30))
    }

    #[test]
    fn a_failing_write_keeps_the_previous_file() {
        let dir = TempDir::new("failing");
        let (path, old, new) = saved_file(&dir);
        for left in [
            0,
            1,
            100,
            crate::persist::HEADER_LEN + 500,
            new.encoded_len() as usize - 1,
        ] {
            let result =
                replace_atomically(&path, |out| new.write_to(FailAfter { inner: out, left }));
            assert!(matches!(result, Err(PersistError::Io(_))), "{left}");
            assert_eq!(fs::read(&path).unwrap(), old, "{left}");
            assert_eq!(dir.entries(), ["cache.irc"], "temporary file left behind");
        }
        // A file that fails validation is refused before a byte is written.
        let mut invalid = new.clone();
        invalid.records[3].normal = Vec3::ZERO;
        assert!(matches!(
            invalid.save(&path),
            Err(PersistError::InvalidRecord { index: 3, .. })
        ));
        assert_eq!(fs::read(&path).unwrap(), old);
        assert_eq!(dir.entries(), ["cache.irc"]);
        // The next save goes through.
        new.save(&path).unwrap();
        assert_eq!(fs::read(&path).unwrap(), encode(&new));
        assert_eq!(dir.entries(), ["cache.irc"]);
    }

    #[test]
    fn a_panic_during_the_save_keeps_the_previous_file() {
        let dir = TempDir::new("panic");
        let (path, old, _) = saved_file(&dir);
        let outcome = std::panic::catch_unwind(|| {
            replace_atomically(&path, |out| {
                out.write_all(&[0xAB; 10_000])?;
                panic!("simulated crash between write and rename");
            })
        });
        assert!(outcome.is_err());
        assert_eq!(fs::read(&path).unwrap(), old);
        assert_eq!(dir.entries(), ["cache.irc"], "temporary file left behind");
    }

    const KILLED_SAVE_DIR: &str = "IRRADIANCE_CACHE_TEST_KILLED_SAVE_DIR";

    /// The child of `a_killed_save_keeps_the_previous_file`: writes a partial file, says so, and
    /// waits to be killed before the rename.
    fn save_until_killed(dir: &Path) -> ! {
        let _ = replace_atomically(dir.join("cache.irc"), |out| {
            out.write_all(&[0xAB; 10_000])?;
            out.flush()?;
            fs::write(dir.join("ready"), b"")?;
            std::thread::sleep(Duration::from_secs(60));
            std::process::exit(3);
        });
        std::process::exit(2);
    }

    #[test]
    fn a_killed_save_keeps_the_previous_file() {
        if let Some(dir) = std::env::var_os(KILLED_SAVE_DIR) {
            save_until_killed(Path::new(&dir));
        }
        let dir = TempDir::new("killed");
        let (path, old, new) = saved_file(&dir);
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args([
                "persist::atomic::tests::a_killed_save_keeps_the_previous_file",
                "--exact",
            ])
            .env(KILLED_SAVE_DIR, &dir.0)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let deadline = Instant::now() + Duration::from_secs(60);
        while !dir.file("ready").exists() {
            if let Some(status) = child.try_wait().unwrap() {
                panic!("the saving process ended by itself: {status}");
            }
            assert!(
                Instant::now() < deadline,
                "the saving process never got ready"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
        child.kill().unwrap();
        child.wait().unwrap();

        assert_eq!(fs::read(&path).unwrap(), old);
        assert!(crate::persist::read_file(&path).is_ok());
        // The partial temporary file stays behind; nothing reads it, and saving still works.
        let leftovers: Vec<String> = dir
            .entries()
            .into_iter()
            .filter(|name| name.ends_with(".tmp"))
            .collect();
        assert_eq!(leftovers.len(), 1, "{:?}", dir.entries());
        new.save(&path).unwrap();
        assert_eq!(fs::read(&path).unwrap(), encode(&new));
    }
}
