//! The `hmappo` binary end to end, one test binary for all commands (each test binary links burn
//! and plotters anew, so one binary saves most of a fresh build's link time).

mod bench;
mod best;
mod checkpoint;
mod config_fuzz;
mod link;
mod overrides;
mod results;
mod sweep;
mod tradeoff;
mod train;
mod util;
