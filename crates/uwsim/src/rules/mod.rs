//! The hand-written rules: [`heuristic`] (the team and the flight of the hand rule, a baseline
//! and the learners' prior), [`rationing`] (its team rule under an energy ration, for episodes
//! whose batteries bind), [`lookahead`] (teams chosen by playing the episode out on copies of
//! the environment), [`prior`] (learned actions as residuals on the heuristic's) and
//! [`delegation`] (the random baseline's teams).

pub mod delegation;
pub mod heuristic;
pub mod lookahead;
pub mod prior;
pub mod rationing;
