//! The vehicles: [`action`] (an AUV's physical action, and raw policy actions mapped to it),
//! [`kinematics`] (motion under thrust and current) and [`energy`] (drag, scanning and
//! transmission energy, the battery). Each AUV's state within a slot is the environment's
//! (`env/auv.rs`), which drives these.

pub mod action;
pub mod energy;
pub mod kinematics;
