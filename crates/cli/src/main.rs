//! `hmappo`: train, evaluate and sweep the dual-timescale H-MAPPO learners on the underwater
//! covert-detection simulator, and compute link budgets.

use std::process::ExitCode;

use clap::Parser;
use hmappo::{args, commands, settings};

/// Exit code for bad input (flags, configs).
const EXIT_USAGE: u8 = 2;

fn main() -> ExitCode {
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return args::report_parse_error(e),
    };
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            let usage = e
                .chain()
                .any(|c| c.downcast_ref::<settings::InputError>().is_some());
            ExitCode::from(if usage { EXIT_USAGE } else { 1 })
        }
    }
}
