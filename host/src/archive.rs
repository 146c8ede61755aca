//! Extraction of an FMU archive into a private temporary directory.

use super::HostError;
use std::io::Read;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A directory under [`std::env::temp_dir`] with a unique name, removed (with its content) on drop.
#[derive(Debug)]
pub struct TempDir {
    path: PathBuf,
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

impl TempDir {
    /// Creates a new, empty directory whose name starts with `prefix`.
    pub fn new(prefix: &str) -> Result<Self, HostError> {
        let base = std::env::temp_dir();
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = base.join(format!("{prefix}-{}-{n}-{nanos:09}", std::process::id()));
            match std::fs::create_dir(&path) {
                Ok(()) => return Ok(Self { path }),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(HostError::Io {
                        context: format!("create {}", path.display()),
                        source: e,
                    });
                }
            }
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

/// The relative path an entry may be written to: plain components only, so nothing can land
/// outside the extraction directory (no `..`, no absolute paths, no drive prefixes).
fn safe_relative_path(name: &str) -> Option<PathBuf> {
    if name.contains('\0') || name.contains('\\') {
        return None;
    }
    let path = Path::new(name);
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::Normal(part) => out.push(part),
            Component::CurDir => {}
            Component::ParentDir | Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    (!out.as_os_str().is_empty()).then_some(out)
}

/// No entry may extract to more than this many bytes (the FMU binaries of this project are a
/// few MB; a zip bomb stops here).
pub const MAX_ENTRY_BYTES: u64 = 1 << 30;
/// All entries together at most.
pub const MAX_TOTAL_BYTES: u64 = 4 << 30;
/// `modelDescription.xml` at most (ours are tens of kB).
pub const MAX_DESCRIPTION_BYTES: u64 = 64 << 20;

/// Extracts every entry of the zip archive `archive` into `into`: plain files and directories
/// only (a symbolic link is refused, so no later entry can be written through one), each
/// within [`MAX_ENTRY_BYTES`] ([`MAX_DESCRIPTION_BYTES`] for `modelDescription.xml`), all within
/// [`MAX_TOTAL_BYTES`].
pub fn extract(archive: &Path, into: &Path) -> Result<(), HostError> {
    let file = std::fs::File::open(archive)
        .map_err(HostError::io(format!("open {}", archive.display())))?;
    let mut zip = zip::ZipArchive::new(std::io::BufReader::new(file))
        .map_err(|e| HostError::Archive(format!("{}: {e}", archive.display())))?;
    let mut total = 0u64;
    for index in 0..zip.len() {
        let mut entry = zip.by_index(index).map_err(|e| {
            HostError::Archive(format!("{}: entry {index}: {e}", archive.display()))
        })?;
        let name = String::from_utf8_lossy(entry.name_raw()).into_owned();
        let relative = match (entry.enclosed_name(), safe_relative_path(&name)) {
            (Some(_), Some(relative)) => relative,
            _ => {
                return Err(HostError::Archive(format!(
                    "{}: entry \"{name}\" would be written outside the extraction directory",
                    archive.display()
                )));
            }
        };
        if entry.is_symlink() {
            return Err(HostError::Archive(format!(
                "{}: entry \"{name}\" is a symbolic link, which an FMU has no use for",
                archive.display()
            )));
        }
        let target = into.join(&relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&target)
                .map_err(HostError::io(format!("create {}", target.display())))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent)
                .map_err(HostError::io(format!("create {}", parent.display())))?;
        }
        let mut out = std::fs::File::create(&target)
            .map_err(HostError::io(format!("create {}", target.display())))?;
        let limit = if relative == Path::new("modelDescription.xml") {
            MAX_DESCRIPTION_BYTES
        } else {
            MAX_ENTRY_BYTES
        }
        .min(MAX_TOTAL_BYTES - total);
        // Read one byte past the limit: the sizes in the archive's directory may lie.
        let written = std::io::copy(&mut (&mut entry).take(limit + 1), &mut out)
            .map_err(HostError::io(format!("extract \"{name}\"")))?;
        if written > limit {
            return Err(HostError::Archive(format!(
                "{}: entry \"{name}\" extracts to more than {limit} bytes (the limit of one entry \
                 is {MAX_ENTRY_BYTES}, of modelDescription.xml {MAX_DESCRIPTION_BYTES}, of the \
                 whole archive {MAX_TOTAL_BYTES})",
                archive.display()
            )));
        }
        total += written;
    }
    Ok(())
}

/// The bytes of one entry of a zip archive (e.g. an FMU's `modelDescription.xml`), without
/// extracting the others.
pub fn read_entry(archive: &Path, name: &str) -> Result<Vec<u8>, HostError> {
    let file = std::fs::File::open(archive)
        .map_err(HostError::io(format!("open {}", archive.display())))?;
    let mut zip = zip::ZipArchive::new(std::io::BufReader::new(file))
        .map_err(|e| HostError::Archive(format!("{}: {e}", archive.display())))?;
    let mut entry = zip
        .by_name(name)
        .map_err(|e| HostError::Archive(format!("{}: {name}: {e}", archive.display())))?;
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut entry, &mut bytes)
        .map_err(HostError::io(format!("{}: read {name}", archive.display())))?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::safe_relative_path;
    use std::path::PathBuf;

    #[test]
    fn zip_slip_paths_are_refused() {
        for bad in [
            "../evil.so",
            "a/../../evil",
            "/etc/passwd",
            "a\\..\\b",
            "",
            "./",
        ] {
            assert_eq!(safe_relative_path(bad), None, "{bad}");
        }
        assert_eq!(
            safe_relative_path("binaries/linux64/M.so"),
            Some(PathBuf::from("binaries/linux64/M.so"))
        );
    }
}
