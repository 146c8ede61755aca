//! Element and signal types defined outside the engine, registered by name.
//!
//! A file entry whose `type` is not built in is kept as an [`ExtensionSpec`] (its type, name and
//! the other keys as JSON) and built by the factory registered for that type. Factories parse
//! their keys with [`ExtensionSpec::parse`] into their own `deny_unknown_fields` structs, so a
//! misspelt key is an error naming the key path, as for the built-in types.
use super::{FileError, Resolver, invalid};
use crate::mbs::force::ForceElement;
use crate::mbs::signal::TimeSignal;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// An entry of an extension type, as written in the file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExtensionSpec {
    #[serde(rename = "type")]
    pub kind: String,
    /// The element's name (signals have none).
    #[serde(default)]
    pub name: String,
    #[serde(flatten)]
    pub fields: serde_json::Map<String, serde_json::Value>,
}

impl ExtensionSpec {
    /// The whole entry (type and name included) as the factory's own struct.
    pub fn parse<T: DeserializeOwned>(&self, path: &str) -> Result<T, FileError> {
        let mut object = self.fields.clone();
        object.insert("type".into(), self.kind.clone().into());
        if !self.name.is_empty() {
            object.insert("name".into(), self.name.clone().into());
        }
        serde_json::from_value(serde_json::Value::Object(object))
            .map_err(|e| invalid(path, e.to_string()))
    }
}

/// Builds a force element from its entry at JSON path `path`.
pub type ForceFactory =
    fn(&ExtensionSpec, &Resolver, &str) -> Result<Box<dyn ForceElement>, FileError>;
/// Builds a time function from its entry at JSON path `path`.
pub type SignalFactory = fn(&ExtensionSpec, &str) -> Result<Arc<dyn TimeSignal>, FileError>;

/// The registry of extension types a file may use.
#[derive(Clone, Default)]
pub struct Extensions {
    forces: Vec<(&'static str, ForceFactory)>,
    signals: Vec<(&'static str, SignalFactory)>,
}

impl Extensions {
    pub fn with_force(mut self, kind: &'static str, factory: ForceFactory) -> Self {
        self.forces.push((kind, factory));
        self
    }

    pub fn with_signal(mut self, kind: &'static str, factory: SignalFactory) -> Self {
        self.signals.push((kind, factory));
        self
    }

    pub(crate) fn force(&self, kind: &str) -> Option<ForceFactory> {
        self.forces
            .iter()
            .find(|(k, _)| *k == kind)
            .map(|&(_, f)| f)
    }

    pub(crate) fn signal(&self, kind: &str) -> Option<SignalFactory> {
        self.signals
            .iter()
            .find(|(k, _)| *k == kind)
            .map(|&(_, f)| f)
    }

    /// The registered force and signal type names (for error messages).
    pub fn force_types(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.forces.iter().map(|(k, _)| *k)
    }

    pub fn signal_types(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.signals.iter().map(|(k, _)| *k)
    }
}
