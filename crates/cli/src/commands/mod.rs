//! One file per subcommand.

mod bench;
mod eval;
mod link;
mod results;
mod sweep;
mod tradeoff;
mod train;

use anyhow::Result;

use crate::args::{Cli, Command};

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Train(a) => train::run(&a),
        Command::Eval(a) => eval::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Tradeoff(a) => tradeoff::run(&a),
        Command::Link(a) => link::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Results(a) => results::run(&a),
    }
}
