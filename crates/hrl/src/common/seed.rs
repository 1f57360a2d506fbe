//! Seeds derived from the run's seed: one stream per purpose and index, so that a run can be
//! resumed anywhere and different purposes never share random numbers.

/// What a derived seed is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Network initialization.
    Init = 1,
    /// The environment of one training episode (index: the episode).
    TrainEpisode = 2,
    /// Action sampling and minibatch shuffling of one training round (index: the round).
    TrainRound = 3,
    /// The environment of one evaluation episode (index: the episode).
    EvalEpisode = 4,
    /// Action sampling during evaluation (index: the episode).
    EvalSampling = 5,
    /// The seed of the evaluations a run makes while it trains (index 0): their episodes are
    /// apart from the training episodes and the same at every evaluation of the run.
    TrainingEval = 6,
    /// The futures the lookahead team prior plays (seed: a hash of the state it plans from;
    /// index: the future).
    LookaheadPrior = 7,
}

/// SplitMix64's finalizer: a bijective scramble of 64 bits.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of `stream`'s `index`-th draw for a run seeded with `seed`.
pub fn derive(seed: u64, stream: Stream, index: u64) -> u64 {
    splitmix(splitmix(splitmix(seed) ^ stream as u64) ^ index)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_and_indices_differ() {
        let a = derive(1, Stream::TrainEpisode, 0);
        assert_ne!(a, derive(1, Stream::TrainEpisode, 1));
        assert_ne!(a, derive(1, Stream::EvalEpisode, 0));
        assert_ne!(a, derive(2, Stream::TrainEpisode, 0));
        assert_eq!(a, derive(1, Stream::TrainEpisode, 0));
    }
}
