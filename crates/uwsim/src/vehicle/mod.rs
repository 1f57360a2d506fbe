//! The vehicles: [`action`] (raw policy actions to physical ones), [`kinematics`] (motion under
//! thrust and current), [`energy`] (drag, scanning and transmission energy, the battery), and
//! each AUV's state within a slot (private to the crate; the environment drives it).

pub mod action;
pub(crate) mod auv;
pub mod energy;
pub mod kinematics;
