//! Where the AUVs' power noise comes from (`train.power_std`). The Gaussian policy's log σ is a
//! learned number per action dimension that does not depend on the state (`"parameter"`, the
//! default): the power explores as widely next to Eve as far from her. With `"state"`, the
//! actor's network has one more output, added to the power's learned log σ row by row, so that
//! the policy can explore the power widely where it does not matter and narrowly where a louder
//! draw breaches for the whole team (the covert power depends on the team's geometry). The
//! extra output starts near 0 (the policy head's small initial weights): an untrained policy
//! explores as the parameter's. `"all"` does the same for every column, the thrust's too (as
//! TorchRL's and BenchMARL's policies; measured worse here, `docs/EXPERIMENTS.md` entry 38).
//! A row's offset log σ is kept within bounds (`crate::dist::ROW_LOG_STD_MAX`): where the power
//! does nothing, nothing else holds it.

use serde::{Deserialize, Serialize};

/// Where the power's log σ comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PowerStd {
    /// One learned log σ, the same in every state (the thrust's is always this).
    #[default]
    Parameter,
    /// The learned log σ plus a network output per row.
    State,
    /// Every column's log σ (the thrust's too) the learned one plus a network output per row.
    All,
}

impl PowerStd {
    /// Whether this is the default (left out of the written settings then, so that runs from
    /// before the setting keep their settings hash and resume).
    pub fn is_parameter(&self) -> bool {
        *self == Self::Parameter
    }

    /// The action dimensions, from the first (the power), whose log σ the network offsets: the
    /// actor's extra outputs.
    pub fn state_dims(self) -> usize {
        match self {
            Self::Parameter => 0,
            Self::State => 1,
            Self::All => crate::action::ACTION_DIM,
        }
    }
}
