//! The low-level action as the learners see it: the raw Gaussian sample is what the buffer
//! stores (the ratio needs it); an [`Actuator`] (in `uwsim::prior`, shared with the Python
//! binding) turns it into a physical action only when sending to the environment: through
//! [`ActionMap`] alone, or as a residual on the heuristic's action (the flight prior,
//! `train.low_prior`).

pub use uwsim::prior::{Actuator, FlightPrior};
pub use uwsim::vehicle::action::{ACTION_DIM, ActionMap};
