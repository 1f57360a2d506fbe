//! Who picks the teams of a batch: the caller (a learned central AUV, through selection steps)
//! or a built-in rule, the baselines' own, whose selection steps then run inside the step that
//! reaches them.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use uwsim::Env;
use uwsim::delegation::random_selection;
use uwsim::heuristic::heuristic_selection;

/// The player of the central AUV.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Central {
    /// The caller: every slot opens with a selection step that reads its team.
    #[default]
    Learned,
    /// The heuristic's team ([`heuristic_selection`]); it may be empty, which passes the slot.
    Heuristic,
    /// Random delegation ([`random_selection`]), drawn from the environment's own generator.
    Random,
}

impl Central {
    /// Every player and the name the Python side passes for it.
    const NAMED: [(Self, &'static str); 3] = [
        (Self::Learned, "learned"),
        (Self::Heuristic, "heuristic"),
        (Self::Random, "random"),
    ];

    /// The player called `name`; the error lists the choices.
    pub fn from_name(name: &str) -> Result<Self, String> {
        let found = Self::NAMED.iter().find(|(_, n)| *n == name);
        found.map(|&(c, _)| c).ok_or_else(|| {
            let names: Vec<&str> = Self::NAMED.iter().map(|(_, n)| *n).collect();
            format!(
                "central: expected one of {}, got {name:?}",
                names.join(", ")
            )
        })
    }

    /// The name `from_name` reads.
    pub fn name(self) -> &'static str {
        let named = Self::NAMED.iter().find(|(c, _)| *c == self);
        named.map(|(_, n)| *n).expect("every player is named")
    }

    /// The built-in rule's team for the slot `env` is about to begin; `None` for the caller.
    pub fn team(self, env: &Env, rng: &mut ChaCha8Rng) -> Option<Vec<bool>> {
        match self {
            Self::Learned => None,
            Self::Heuristic => Some(heuristic_selection(env)),
            Self::Random => Some(random_selection(env.num_auvs(), rng)),
        }
    }
}

/// The stream of ChaCha8 that random delegation draws from: apart from the world's draws.
const DELEGATION_STREAM: u64 = 0x6465_6c65_6761_7465;

/// The random-delegation generator of the episode of `seed` (reseeded at every reset, so that
/// an episode's teams depend on its seed alone).
pub fn delegation_rng(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(DELEGATION_STREAM);
    rng
}
