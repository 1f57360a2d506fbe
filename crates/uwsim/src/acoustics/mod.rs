//! Acoustics: how sound carries a message and how Eve hears it. [`propagation`] (Thorp absorption
//! and spreading), [`noise`] (the four ambient sources), [`link`] (SNR and Shannon rates),
//! [`covert`] (Eve's summed SNR, the KL divergence and the covert bounds) and [`budget`] (one
//! link's figures together, as `hmappo link` prints them).

pub mod budget;
pub mod covert;
pub mod link;
pub mod noise;
pub mod propagation;
