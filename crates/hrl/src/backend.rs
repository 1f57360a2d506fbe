//! The burn backend, chosen at run time. `flex` is always built; `ndarray` only with the cargo
//! feature `ndarray` (`cargo build --release --features ndarray`), because it costs a large part
//! of a first build (see `docs/BENCHMARKS.md`) and is slower here.
//!
//! H-MAPPO's update and policy call run on plain buffers ([`crate::dense`]), so the backend is
//! what MADDPG computes on, and what every network is built and recorded with.

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

/// A CPU backend of burn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "&'static str")]
pub enum Backend {
    /// burn's `flex` CPU backend (the default: the faster of the two here, see
    /// `docs/BENCHMARKS.md`).
    #[default]
    Flex,
    /// burn's `ndarray` CPU backend (with the `ndarray` feature).
    #[cfg(feature = "ndarray")]
    Ndarray,
}

impl Backend {
    /// Every backend this build has.
    pub const BUILT: &[Backend] = &[
        Backend::Flex,
        #[cfg(feature = "ndarray")]
        Backend::Ndarray,
    ];

    /// The autodiff device of this backend (inference uses its `inner()`).
    #[allow(deprecated)] // burn 0.22 deprecates ndarray; it stays selectable for comparison.
    pub fn device(self) -> Device {
        match self {
            Backend::Flex => Device::flex(),
            #[cfg(feature = "ndarray")]
            Backend::Ndarray => Device::ndarray(),
        }
        .autodiff()
    }

    /// The backend's name as written in configs.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Flex => "flex",
            #[cfg(feature = "ndarray")]
            Backend::Ndarray => "ndarray",
        }
    }
}

impl From<Backend> for &'static str {
    fn from(b: Backend) -> Self {
        b.name()
    }
}

impl TryFrom<String> for Backend {
    type Error = String;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

impl std::str::FromStr for Backend {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "flex" => Ok(Backend::Flex),
            #[cfg(feature = "ndarray")]
            "ndarray" => Ok(Backend::Ndarray),
            #[cfg(not(feature = "ndarray"))]
            "ndarray" => Err("the ndarray backend is not in this build: rebuild with \
                 `--features ndarray` (for example `cargo run --release --features ndarray -- …`), \
                 or use flex, the default"
                .into()),
            other => Err(format!(
                "unknown backend `{other}` (expected flex or ndarray)"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back() {
        for &b in Backend::BUILT {
            assert_eq!(b.name().parse::<Backend>(), Ok(b));
        }
        let e = "tensorflow".parse::<Backend>().unwrap_err();
        assert!(e.contains("unknown backend"), "{e}");
    }

    // With the feature, ndarray builds, runs and differentiates a network like flex.
    #[cfg(feature = "ndarray")]
    #[test]
    fn the_ndarray_backend_computes_what_flex_computes() {
        use crate::nets::Critic;
        use burn::tensor::{Tensor, TensorData};
        use rand::SeedableRng;
        let value = |b: Backend| {
            let device = b.device();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
            let critic = Critic::new(3, &[8], &mut rng, &device);
            let x =
                Tensor::<2>::from_data(TensorData::new(vec![0.5f32, -1.0, 2.0], [1, 3]), &device);
            let v = critic.value(x);
            let _ = v.clone().sum().backward();
            v.into_data()
                .convert::<f32>()
                .try_into_vec::<f32>()
                .unwrap()[0]
        };
        let (flex, ndarray) = (value(Backend::Flex), value(Backend::Ndarray));
        assert!((flex - ndarray).abs() < 1e-5, "{flex} vs {ndarray}");
    }

    // Without the feature, asking for ndarray says how to get it.
    #[cfg(not(feature = "ndarray"))]
    #[test]
    fn ndarray_without_the_feature_says_how_to_enable_it() {
        let e = "ndarray".parse::<Backend>().unwrap_err();
        assert!(e.contains("--features ndarray"), "{e}");
    }
}
