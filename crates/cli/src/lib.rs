//! The `hmappo` command line as a library: argument definitions, the commands, settings files,
//! metrics files, figures and progress display. The binary (`src/main.rs`) parses the arguments,
//! runs the command and maps errors to exit codes; the fuzz targets reach the config parser
//! through [`settings`].

pub mod args;
pub mod best_policy;
pub mod commands;
pub mod eval_curve;
pub mod metrics;
pub mod plot;
pub mod progress;
pub mod report;
pub mod results;
pub mod run_lock;
pub mod runs;
pub mod settings;
pub mod tables;
pub mod training;
