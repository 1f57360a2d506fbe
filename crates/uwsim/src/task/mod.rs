//! The task model: [`area`] (the target area, sub-target placement, coverage, Eq. 9) and
//! [`phases`] (the four delays, Eqs. 8, 10–12, the phases of a selected AUV's slot with its
//! upload, and cooperation efficiency η, Eq. 14). Their items are re-exported here.

pub mod area;
pub mod phases;

pub use area::*;
pub use phases::*;
