//! The burn backend, chosen at run time.

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

/// A CPU backend of burn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// burn's `flex` CPU backend (the default: the faster of the two here, see
    /// `docs/BENCHMARKS.md`).
    #[default]
    Flex,
    /// burn's `ndarray` CPU backend.
    Ndarray,
}

impl Backend {
    /// The autodiff device of this backend (inference uses its `inner()`).
    #[allow(deprecated)] // burn 0.22 deprecates ndarray; it stays selectable for comparison.
    pub fn device(self) -> Device {
        match self {
            Backend::Flex => Device::flex(),
            Backend::Ndarray => Device::ndarray(),
        }
        .autodiff()
    }

    /// The backend's name as written in configs.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Flex => "flex",
            Backend::Ndarray => "ndarray",
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "flex" => Ok(Backend::Flex),
            "ndarray" => Ok(Backend::Ndarray),
            other => Err(format!(
                "unknown backend `{other}` (expected flex or ndarray)"
            )),
        }
    }
}
