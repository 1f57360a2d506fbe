//! Learning tests, one test binary: each learner must solve a small task that a broken learner
//! cannot (`ppo`: PPO, the Bernoulli selector and MAPPO; `maddpg`: MADDPG).

mod maddpg;
mod ppo;
