//! SSP 1.0 packages (`.ssp`): a zip archive with `SystemStructure.ssd` at its root and the
//! FMUs and parameter sets it references under `resources/`.

use super::system::System;
use super::{ssd, ssv};
use crate::HostError;
use crate::archive::{TempDir, extract};
use std::io::Write;
use std::path::{Component as PathPart, Path, PathBuf};

/// The default SSD every package has (SSP 1.0, section 3).
pub const SSD_FILE: &str = "SystemStructure.ssd";

/// An opened package: extracted into a private directory (removed on drop) and its default
/// SSD read, with every parameter binding resolved.
pub struct Ssp {
    dir: TempDir,
    archive: PathBuf,
    pub system: System,
}

/// The path a relative URI of the SSD names inside the package, if it stays inside (no
/// scheme, no absolute path, no `..`, no fragment).
fn inside(root: &Path, uri: &str) -> Option<PathBuf> {
    if uri.contains(':') || uri.contains('#') || uri.contains('\\') || uri.starts_with('/') {
        return None;
    }
    let mut path = root.to_path_buf();
    for part in Path::new(uri).components() {
        match part {
            PathPart::Normal(p) => path.push(p),
            PathPart::CurDir => {}
            PathPart::ParentDir | PathPart::RootDir | PathPart::Prefix(_) => return None,
        }
    }
    Some(path)
}

impl Ssp {
    pub fn open(path: impl AsRef<Path>) -> Result<Self, HostError> {
        let archive = path.as_ref().to_path_buf();
        let dir = TempDir::new("sfmu-ssp")?;
        extract(&archive, dir.path())?;
        let ssd_path = dir.path().join(SSD_FILE);
        let text = std::fs::read_to_string(&ssd_path).map_err(HostError::io(format!(
            "{}: read {SSD_FILE}",
            archive.display()
        )))?;
        let root = dir.path().to_path_buf();
        let mut read = |uri: &str| -> Result<String, String> {
            let file = inside(&root, uri)
                .ok_or_else(|| format!("\"{uri}\" is not a relative path inside the package"))?;
            std::fs::read_to_string(&file).map_err(|e| format!("{uri}: {e}"))
        };
        let system = ssd::read(&text, &mut read).map_err(|e| {
            HostError::Description(format!("{}: {SSD_FILE}: {e}", archive.display()))
        })?;
        Ok(Self {
            dir,
            archive,
            system,
        })
    }

    /// The archive this was opened from.
    pub fn archive(&self) -> &Path {
        &self.archive
    }

    /// The extracted FMU of a component.
    pub fn component_fmu(&self, source: &str) -> Result<PathBuf, HostError> {
        inside(self.dir.path(), source)
            .filter(|p| p.is_file())
            .ok_or_else(|| {
                HostError::Archive(format!(
                    "{}: component source \"{source}\" is not a file of the package",
                    self.archive.display()
                ))
            })
    }
}

/// Writes `system` as an SSP package to `out` (through a temporary name, so a reader never sees
/// half a package): the SSD, one SSV per component with parameters, and for every distinct
/// component source the FMU file `fmus` maps it to.
pub fn write(system: &System, fmus: &[(String, PathBuf)], out: &Path) -> Result<(), String> {
    system.check()?;
    for c in &system.components {
        if !c
            .name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
        {
            return Err(format!(
                "component \"{}\": the writer takes names of ASCII letters, digits, _ and - (its SSV file is named after it)",
                c.name
            ));
        }
    }
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", out.display());
    let partial = out.with_extension("ssp.partial");
    let file = std::fs::File::create(&partial).map_err(|e| fail(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let mut entry = |name: &str, bytes: &[u8]| -> Result<(), String> {
        zip.start_file(name, options).map_err(|e| fail(&e))?;
        zip.write_all(bytes).map_err(|e| fail(&e))
    };
    entry(SSD_FILE, ssd::write(system).as_bytes())?;
    let mut written: Vec<&str> = Vec::new();
    for c in &system.components {
        if !c.parameters.is_empty() {
            entry(
                &ssd::parameter_file(c),
                ssv::write(&system.parameter_set, &c.parameters).as_bytes(),
            )?;
        }
        if written.contains(&c.source.as_str()) {
            continue;
        }
        if inside(Path::new(""), &c.source).is_none() {
            return Err(format!(
                "component \"{}\": source \"{}\" is not a relative path inside the package",
                c.name, c.source
            ));
        }
        let (_, file) = fmus.iter().find(|(s, _)| *s == c.source).ok_or_else(|| {
            format!(
                "component \"{}\": no FMU file given for \"{}\"",
                c.name, c.source
            )
        })?;
        let bytes = std::fs::read(file).map_err(|e| format!("{}: {e}", file.display()))?;
        entry(&c.source, &bytes)?;
        written.push(&c.source);
    }
    zip.finish().map_err(|e| fail(&e))?;
    std::fs::rename(&partial, out).map_err(|e| fail(&e))
}
