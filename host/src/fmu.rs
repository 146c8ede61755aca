//! An FMU archive: extracted, described and loaded.
//!
//! `unsafe` is allowed in this module for one call: fmi2Instantiate through its C function
//! pointer.

use super::HostError;
use super::api::Api;
use super::archive::{TempDir, extract};
use super::callbacks::{CallbackSet, Callbacks, Log};
use super::instance::Instance;
use super::uri::path_to_file_uri;
use std::ffi::{CString, c_char, c_int, c_uint};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use suspension_fmu::abi;
use suspension_fmu::model_description::{ModelDescription, ScalarVariable};

/// `fmi2Type`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmuType {
    ModelExchange,
    CoSimulation,
    /// Any other value, for negative tests.
    Raw(c_uint),
}

impl FmuType {
    fn raw(self) -> c_uint {
        match self {
            FmuType::ModelExchange => abi::fmi2ModelExchange,
            FmuType::CoSimulation => abi::fmi2CoSimulation,
            FmuType::Raw(raw) => raw,
        }
    }
}

/// What the loaded FMU shares with its instances. Field order is drop order: the library is
/// unloaded before its directory is removed.
pub(crate) struct Loaded {
    pub(crate) api: Api,
    pub(crate) description: ModelDescription,
    pub(crate) dir: TempDir,
}

/// An opened FMU: the archive extracted to a temporary directory (removed when the last
/// instance and this value are dropped), its model description and its loaded binary.
pub struct Fmu {
    shared: Arc<Loaded>,
    archive: PathBuf,
}

/// Every argument of fmi2Instantiate, for calls a normal host would not make.
/// `None` strings are passed as NULL.
#[derive(Clone, Debug)]
pub struct InstantiateArgs {
    pub name: Option<String>,
    pub fmu_type: FmuType,
    pub guid: Option<String>,
    pub resource_location: Option<String>,
    pub callbacks: CallbackSet,
    pub visible: bool,
    pub logging_on: bool,
    /// Receives the log, also when instantiation fails.
    pub log: Log,
}

fn c_string(text: &Option<String>, what: &str) -> Result<Option<CString>, HostError> {
    text.as_deref()
        .map(|t| {
            CString::new(t).map_err(|_| HostError::Invalid(format!("{what} contains a NUL byte")))
        })
        .transpose()
}

fn ptr(text: &Option<CString>) -> *const c_char {
    text.as_ref().map_or(std::ptr::null(), |t| t.as_ptr())
}

impl Fmu {
    /// Extracts the archive, parses `modelDescription.xml` and loads
    /// `binaries/linux64/<modelIdentifier>.so` with all 34 FMI 2.0 CS functions.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, HostError> {
        let archive = path.as_ref().to_path_buf();
        let dir = TempDir::new("sfmu-host")?;
        extract(&archive, dir.path())?;
        let xml_path = dir.path().join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(HostError::io(format!("read {}", xml_path.display())))?;
        let description = ModelDescription::parse(&xml)
            .map_err(|e| HostError::Description(format!("{}: {e}", archive.display())))?;
        let identifier = description
            .model_identifier()
            .ok_or_else(|| {
                HostError::Description(format!(
                    "{}: no <CoSimulation> element (this host drives Co-Simulation FMUs)",
                    archive.display()
                ))
            })?
            .to_string();
        let binary = dir
            .path()
            .join("binaries")
            .join("linux64")
            .join(format!("{identifier}.so"));
        if !binary.is_file() {
            return Err(HostError::Library(format!(
                "{}: no binaries/linux64/{identifier}.so",
                archive.display()
            )));
        }
        let api = Api::load(&binary)?;
        Ok(Self {
            shared: Arc::new(Loaded {
                api,
                description,
                dir,
            }),
            archive,
        })
    }

    /// The archive this was opened from.
    pub fn archive(&self) -> &Path {
        &self.archive
    }

    pub fn description(&self) -> &ModelDescription {
        &self.shared.description
    }

    pub fn api(&self) -> &Api {
        &self.shared.api
    }

    pub fn model_name(&self) -> &str {
        &self.shared.description.model_name
    }

    pub fn guid(&self) -> &str {
        &self.shared.description.guid
    }

    /// The directory the archive was extracted to.
    pub fn extracted_dir(&self) -> &Path {
        self.shared.dir.path()
    }

    /// `<extracted>/resources` (it may not exist if the FMU has no resources).
    pub fn resource_dir(&self) -> PathBuf {
        self.extracted_dir().join("resources")
    }

    /// `file:///…/resources`, percent-encoded.
    pub fn resource_uri(&self) -> String {
        path_to_file_uri(&self.resource_dir())
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.shared.description.variable(name)
    }

    /// The value reference of the variable with this name.
    pub fn vr(&self, name: &str) -> Result<u32, HostError> {
        self.variable(name)
            .map(|v| v.value_reference)
            .ok_or_else(|| HostError::UnknownVariable(name.to_string()))
    }

    /// The arguments a normal host passes: Co-Simulation, this FMU's GUID, the resource URI,
    /// the standard callbacks, not visible.
    pub fn instantiate_args(&self, name: &str, logging_on: bool) -> InstantiateArgs {
        InstantiateArgs {
            name: Some(name.to_string()),
            fmu_type: FmuType::CoSimulation,
            guid: Some(self.guid().to_string()),
            resource_location: Some(self.resource_uri()),
            callbacks: CallbackSet::Standard,
            visible: false,
            logging_on,
            log: Log::new(),
        }
    }

    /// fmi2Instantiate with the normal arguments.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance, HostError> {
        let args = self.instantiate_args(name, logging_on);
        let log = args.log.clone();
        self.instantiate_raw(&args)
            .ok_or_else(|| HostError::Instantiate {
                name: name.to_string(),
                log: log.messages(),
            })
    }

    /// fmi2Instantiate with any arguments; `None` when it returns NULL (the reason, if the
    /// FMU gave one, is in `args.log`). Also `None` if a string contains a NUL byte.
    pub fn instantiate_raw(&self, args: &InstantiateArgs) -> Option<Instance> {
        let name = c_string(&args.name, "instanceName").ok()?;
        let guid = c_string(&args.guid, "fmuGUID").ok()?;
        let resources = c_string(&args.resource_location, "fmuResourceLocation").ok()?;
        let callbacks = Callbacks::new(args.log.clone(), args.callbacks);
        // SAFETY: every pointer is NULL or valid for the call; the callback struct and what it points to live in `callbacks`, which the Instance owns until after fmi2FreeInstance.
        let component = unsafe {
            (self.shared.api.instantiate)(
                ptr(&name),
                args.fmu_type.raw(),
                ptr(&guid),
                ptr(&resources),
                callbacks.as_ptr(),
                c_int::from(args.visible),
                c_int::from(args.logging_on),
            )
        };
        if component.is_null() {
            return None;
        }
        Some(Instance::new(
            component,
            Arc::clone(&self.shared),
            callbacks,
            args.name.clone().unwrap_or_default(),
        ))
    }
}
