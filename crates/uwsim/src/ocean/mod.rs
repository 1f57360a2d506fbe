//! The ocean the AUVs fly through: [`current`] (the Lamb–Oseen vortices of the paper's current
//! field).

pub mod current;
