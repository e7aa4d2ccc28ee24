//! Why a scene cannot be read, assembled or run.

use std::fmt;
use std::path::PathBuf;

/// A scene that cannot be used; every variant's message names what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneError {
    /// The file could not be read.
    Io { path: PathBuf, message: String },
    /// The TOML is malformed or has an unknown / mistyped key (toml's message names the key).
    Parse { path: PathBuf, message: String },
    /// A `--set key.path=value` argument is malformed or cannot be applied.
    Override { argument: String, message: String },
    /// A value is out of range or inconsistent with another (names the key).
    Invalid { path: PathBuf, message: String },
    /// The scheme cannot simulate an effect the scene declares.
    UnsupportedEffect { scheme: String, effect: String },
    /// A scheme kind that pmol knows but does not implement yet.
    NotImplemented { scheme: String },
    /// The scheme refused its configuration or the initial state.
    Scheme(String),
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, message } => write!(f, "{}: {message}", path.display()),
            Self::Parse { path, message } => {
                write!(f, "{}: {}", path.display(), message.trim_end())
            }
            Self::Override { argument, message } => match argument.strip_prefix('-') {
                Some(path) => write!(f, "--unset {path}: {message}"),
                None => write!(f, "--set {argument}: {message}"),
            },
            Self::Invalid { path, message } => write!(f, "{}: {message}", path.display()),
            Self::UnsupportedEffect { scheme, effect } => {
                write!(
                    f,
                    "scheme '{scheme}' does not support the effect '{effect}'"
                )
            }
            Self::NotImplemented { scheme } => {
                let implemented: Vec<&str> = crate::scene::SCHEME_KINDS
                    .iter()
                    .filter(|k| k.1)
                    .map(|k| k.0)
                    .collect();
                write!(
                    f,
                    "scheme '{scheme}' is not implemented yet (implemented: {})",
                    implemented.join(", ")
                )
            }
            Self::Scheme(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for SceneError {}
