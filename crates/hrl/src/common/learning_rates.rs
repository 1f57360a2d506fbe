//! The learning-rate schedule's factor on a learner's step sizes, applied in one place: every
//! learner's settings with an actor's and a critic's rate name them through [`LearningRates`],
//! and the round context ([`RoundCtx`](crate::lockstep::RoundCtx)) hands out the settings
//! [`scaled`] by `TrainConfig::lr_scale` of the round's first episode.

/// Settings that hold a learner's step sizes.
pub trait LearningRates: Clone {
    /// The actor's and the critic's learning rates, writable.
    fn rates_mut(&mut self) -> [&mut f64; 2];
}

/// `cfg` with each of its learning rates multiplied by `scale`.
pub fn scaled<C: LearningRates>(cfg: &C, scale: f64) -> C {
    let mut c = cfg.clone();
    for rate in c.rates_mut() {
        *rate *= scale;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone)]
    struct Two(f64, f64, f64);

    impl LearningRates for Two {
        fn rates_mut(&mut self) -> [&mut f64; 2] {
            [&mut self.0, &mut self.1]
        }
    }

    #[test]
    fn both_rates_are_scaled_and_nothing_else() {
        let s = scaled(&Two(2.0, 4.0, 8.0), 0.5);
        assert_eq!((s.0, s.1, s.2), (1.0, 2.0, 8.0));
    }
}
