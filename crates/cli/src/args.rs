//! Command-line arguments. Every flag states its unit.
//!
//! The doc comments of the argument structs are clap's `--help` text, written for a terminal:
//! placeholders such as `<config name>` and `[train]` are meant literally, not as HTML or links.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

/// Covert cooperative target detection with AUVs: simulator and dual-timescale H-MAPPO trainer.
#[derive(Debug, Parser)]
#[command(name = "hmappo", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Train H-MAPPO (or MADDPG) on a scenario; writes config.toml, metrics.csv, checkpoint/ and
    /// figures/ to --out.
    Train(TrainArgs),
    /// Evaluate checkpoints and baselines on the same seeded episodes; writes eval.json and the
    /// radar and trajectories figures.
    Eval(EvalArgs),
    /// Train and evaluate every (ε, seed, algo) point; writes sweep.csv and figures/sweep.
    Sweep(SweepArgs),
    /// Play fixed team sizes, the heuristic and the oracle at each ε on the same seeded
    /// episodes: the model's covertness trade-off before any learning. Writes tradeoff.json and
    /// figures/tradeoff.
    Tradeoff(TradeoffArgs),
    /// Print the link budget of one acoustic link as the environment computes it.
    Link(LinkArgs),
    /// Measure the environment and learner hot paths on this machine.
    Bench(BenchArgs),
    /// Write docs/RESULTS.md and the README's headline table from the documents in
    /// docs/results/ (run from the repository's root); --check only compares.
    Results(ResultsArgs),
}

/// `hmappo results`.
#[derive(Debug, Args)]
pub struct ResultsArgs {
    /// Folder of the documents (eval.json, sweep.csv, tradeoff.json files).
    #[arg(long, value_name = "DIR", default_value = "docs/results")]
    pub results: PathBuf,
    /// The results page to write.
    #[arg(long, value_name = "FILE", default_value = "docs/RESULTS.md")]
    pub page: PathBuf,
    /// The README whose headline table (between its two markers) is replaced.
    #[arg(long, value_name = "FILE", default_value = "README.md")]
    pub readme: PathBuf,
    /// Write nothing; exit 1 when the page or the README's table differs from what would be
    /// written.
    #[arg(long)]
    pub check: bool,
}

/// `hmappo bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print one JSON object on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// burn backend the learner workload's networks are built with (its update and policy
    /// call run on plain buffers whatever the backend; ndarray needs the `ndarray` feature).
    #[arg(long, value_name = "NAME", default_value = "flex")]
    pub backend: hrl::backend::Backend,
    /// Threads of the all-cores environment measurement [default: the cores available].
    /// burn's own thread pool follows RAYON_NUM_THREADS.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Timed repetitions per measurement (the median is reported), after a warm-up.
    #[arg(long, value_name = "N", default_value_t = 7, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub repetitions: u64,
    /// Also time checkpoint writes of both learners at the paper's sizes, and the share of
    /// their checksums (writes about 130 MB at a time to the system's temporary folder).
    #[arg(long)]
    pub checkpoint: bool,
}

/// `hmappo sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Config files (TOML), one scenario each, e.g. configs/paper.toml or
    /// configs/scenarios/*.toml; every point of the sweep is trained on each. A scenario is
    /// named by its file name, so no two may share one.
    #[arg(long, value_name = "FILE", num_args = 1.., required_unless_present = "collect")]
    pub config: Vec<PathBuf>,
    /// Covertness parameters ε, comma-separated, each in (0, 1) [default: each config's own
    /// scenario.covert.epsilon].
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub epsilon: Vec<f64>,
    /// Seeds, comma-separated [default: the config's train.seed].
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// Learners, comma-separated: hmappo, maddpg.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        default_value = "hmappo"
    )]
    pub algos: Vec<hrl::config::Algo>,
    /// Training episodes per point, comma-separated: several make a budget axis (the
    /// sample-efficiency curve, `figures/budget`), each point's folder then ending in `-ep<N>`
    /// [default: the config's train.episodes].
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub episodes: Vec<usize>,
    /// Evaluation episodes per point and method.
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub eval_episodes: u64,
    /// Seed of the evaluation episodes.
    #[arg(long, value_name = "N", default_value_t = 12345)]
    pub eval_seed: u64,
    /// Baselines evaluated at the first learner's points, comma-separated: random, heuristic,
    /// rationed (the heuristic's team within the slot's share of the fleet's charge), team-K
    /// (the K nearest AUVs that can afford the trip), oracle (the myopic oracle: the best team
    /// of each slot, found by flying all 2^N − 1 with the heuristic), oracle-greedy (the same
    /// found by a greedy add/drop search, for large fleets), oracle-lookahead (a bound: the
    /// team whose rest of the episode under the rationing rule ends best), lookahead (the same
    /// on 8 futures drawn afresh: a planner that does not see the future), and heuristic-teams /
    /// heuristic-flight (one level of the point's learner, the other the heuristic's).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "random,heuristic,oracle", value_parser = parse_baseline)]
    pub baselines: Vec<String>,
    /// Output folder: one run folder per point, sweep.csv, figures/ [default:
    /// runs/sweep-<config name>, or runs/sweep-scenarios for several configs].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only the points i with i mod N = I (0-based), e.g. 0/4 … 3/4 for a job array;
    /// `--collect` merges them afterwards.
    #[arg(long, value_name = "I/N", conflicts_with = "collect")]
    pub shard: Option<Shard>,
    /// Merge the finished points under DIR into DIR/sweep.csv and DIR/figures/sweep, training
    /// nothing.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "epsilon"])]
    pub collect: Option<PathBuf>,
    /// Config overrides (--set KEY=VALUE).
    #[command(flatten)]
    pub overrides: Overrides,
}

/// A shard `I/N` of a sweep: the points whose index modulo N is I.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not I/N (e.g. 0/4)"))?;
        let parse = |x: &str| {
            x.trim()
                .parse::<usize>()
                .map_err(|_| format!("`{s}` is not I/N (e.g. 0/4)"))
        };
        let (index, count) = (parse(i)?, parse(n)?);
        if count == 0 || index >= count {
            return Err(format!("`{s}`: need 0 <= I < N"));
        }
        Ok(Self { index, count })
    }
}

/// `--overlay FILE` and `--set KEY=VALUE`, shared by every command that reads a config.
#[derive(Debug, Clone, Default, Args)]
pub struct Overrides {
    /// Apply the fields FILE sets itself (not those of the files it extends) over the config
    /// file, before any --set; repeatable, applied in order. E.g. --config
    /// configs/scenarios/n7-eve-corner-eps0.02.toml --overlay configs/paper-scratch.toml learns
    /// that scenario with the paper's scratch formulation
    #[arg(long = "overlay", value_name = "FILE")]
    pub overlay: Vec<std::path::PathBuf>,
    /// Override one config field by its dotted TOML path, after the config file; repeatable,
    /// applied in order. VALUE is a TOML value (0.02, true, [64, 64], "none") or a bare word.
    /// E.g. --set scenario.covert.epsilon=0.02 --set train.num_envs=16
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// The baselines `--baselines` offers by name; `team-K` (K ≥ 1) besides.
pub const BASELINES: [&str; 9] = [
    "random",
    "heuristic",
    "rationed",
    "oracle",
    "oracle-greedy",
    "oracle-lookahead",
    "lookahead",
    "heuristic-teams",
    "heuristic-flight",
];

/// One `--baselines` entry: a name of [`BASELINES`] or `team-K` with K ≥ 1 (checked against
/// the fleet's size when the baseline runs).
fn parse_baseline(s: &str) -> Result<String, String> {
    if BASELINES.contains(&s) {
        return Ok(s.to_owned());
    }
    match s.strip_prefix("team-").map(str::parse::<usize>) {
        Some(Ok(k)) if k >= 1 => Ok(s.to_owned()),
        _ => Err(format!(
            "not a baseline: {s} (one of {}, or team-K with K >= 1)",
            BASELINES.join(", ")
        )),
    }
}

/// `hmappo eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// A run folder (its policy: `best/` when the run kept one with `train.keep_best`, else
    /// `checkpoint/`) or one of its checkpoint folders; repeat to compare several. The run's
    /// `config.toml` gives the scenario.
    #[arg(long, value_name = "DIR", required = true)]
    pub checkpoint: Vec<PathBuf>,
    /// Baselines to run too, comma-separated: random (random teams, the first checkpoint's
    /// AUV policy), heuristic, rationed (the heuristic's team within the slot's share of the
    /// fleet's charge: the fleet's charge over the slots left), team-K (the K nearest AUVs that
    /// can afford the trip, flown by the heuristic), oracle (the myopic oracle: the best team
    /// of each slot, found by flying all 2^N − 1 teams with the heuristic; N ≤ 12),
    /// oracle-greedy (the same found by a greedy add/drop search from the best teams of one
    /// and two, for large fleets), oracle-lookahead (a bound on planning: of the teams of the
    /// k nearest, the one whose rest of the episode, played by the rationing rule on an exact
    /// copy of the environment, ends best), lookahead (the same ranked by the mean over 8
    /// futures drawn afresh: a planner that does not see the episode's future), heuristic-teams
    /// (the heuristic's teams, the first checkpoint's AUV policy) and heuristic-flight (the
    /// first checkpoint's teams, flown by the heuristic).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "random,heuristic,oracle", value_parser = parse_baseline)]
    pub baselines: Vec<String>,
    /// Evaluation episodes per method.
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub episodes: u64,
    /// Output folder [default: the first checkpoint's run folder].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The terminal table shows every metric of eval.json, not only the headline ones.
    #[arg(long)]
    pub all_metrics: bool,
    /// The episodes' seed and the output.
    #[command(flatten)]
    pub play: PlayArgs,
    /// Config overrides (--set KEY=VALUE).
    #[command(flatten)]
    pub overrides: Overrides,
}

/// What `eval` and `tradeoff` share: the seed of the episodes every method plays, and whether
/// the document goes to stdout.
#[derive(Debug, Args)]
pub struct PlayArgs {
    /// Seed of the episodes (starts, targets, currents); every method plays the same ones.
    #[arg(long, value_name = "N", default_value_t = 12345)]
    pub seed: u64,
    /// Print the document (eval.json, tradeoff.json) on stdout and nothing else there.
    #[arg(long)]
    pub json: bool,
}

/// `hmappo train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Config file (TOML): [scenario.*] and [train] tables, e.g. configs/paper.toml.
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// Learner to train: hmappo (the paper's method) or maddpg (the flat baseline)
    /// [default: the config's train.algo, hmappo].
    #[arg(long, value_name = "ALGO")]
    pub algo: Option<hrl::config::Algo>,
    /// Seed of the run [default: the config's train.seed].
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Output folder [default: runs/<config name>-seed<N>; runs/<config name>-maddpg-seed<N> for maddpg].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Episodes to train [default: the config's train.episodes].
    #[arg(long, value_name = "N")]
    pub episodes: Option<usize>,
    /// Covertness parameter ε in (0, 1) [default: the config's scenario.covert.epsilon].
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Write a checkpoint every N episodes [default: the config's train.checkpoint_every].
    #[arg(long, value_name = "N")]
    pub checkpoint_every: Option<usize>,
    /// Threads of the run; results are the same bits for any N [default: the config's
    /// train.threads, whose 0 means one per core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Start afresh even if --out already holds a run (its files are replaced).
    #[arg(long)]
    pub force: bool,
    /// Config overrides (--set KEY=VALUE).
    #[command(flatten)]
    pub overrides: Overrides,
}

/// `hmappo tradeoff`.
#[derive(Debug, Args)]
pub struct TradeoffArgs {
    /// Config file (TOML) whose scenario is played, e.g. configs/paper.toml.
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// Covertness parameters ε, comma-separated, each in (0, 1).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_negative_numbers = true,
        required = true
    )]
    pub epsilon: Vec<f64>,
    /// Episodes per ε and policy (the same seeded episodes for all).
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub episodes: u64,
    /// Output folder for tradeoff.json and figures/ [default: runs/tradeoff-<config name>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The episodes' seed and the output.
    #[command(flatten)]
    pub play: PlayArgs,
    /// Config overrides (--set KEY=VALUE).
    #[command(flatten)]
    pub overrides: Overrides,
}

/// `hmappo link`.
#[derive(Debug, Args)]
pub struct LinkArgs {
    /// Scenario file (TOML); default: the paper scenario built into the binary.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Distance between each AUV and the receiver, m (Eve for SNR and covertness, the central
    /// AUV for the rate).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub distance_m: f64,
    /// Transmit power of each AUV, W.
    #[arg(long, value_name = "W", allow_negative_numbers = true)]
    pub power_w: f64,
    /// Carrier frequency, kHz [default: the config's, 30].
    #[arg(long, value_name = "KHZ", allow_negative_numbers = true)]
    pub freq_khz: Option<f64>,
    /// Shipping activity s in [0, 1] [default: the config's, 0.5].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub shipping: Option<f64>,
    /// Wind speed, m/s [default: the config's, 0].
    #[arg(long, value_name = "MPS", allow_negative_numbers = true)]
    pub wind_mps: Option<f64>,
    /// Number of identical co-located AUVs transmitting at once, each at --power-w.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub auvs: usize,
    /// Covertness parameter ε in (0, 1) [default: the config's, 0.05].
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Print one JSON object on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Config overrides (--set KEY=VALUE).
    #[command(flatten)]
    pub overrides: Overrides,
}

/// Prints a clap error: help and version as usual, anything else as one line. Exit code 2.
pub fn report_parse_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp
        | ErrorKind::DisplayVersion
        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            }
        }
        _ => {
            let text = e.render().to_string();
            let message: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty() && !l.starts_with("Usage:"))
                .map(str::trim)
                .collect();
            eprintln!("{} (see --help)", message.join(" "));
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// clap's own consistency checks of every flag, default and conflict.
    #[test]
    fn the_command_line_definition_is_consistent() {
        super::Cli::command().debug_assert();
    }

    #[test]
    fn baselines_are_names_or_team_sizes() {
        for ok in ["rationed", "oracle", "team-1", "team-12"] {
            assert_eq!(super::parse_baseline(ok).as_deref(), Ok(ok));
        }
        for bad in ["team-0", "team-", "team-x", "team--1", "oracles", ""] {
            let e = super::parse_baseline(bad).unwrap_err();
            assert!(
                e.contains("not a baseline") && e.contains("team-K"),
                "{bad}: {e}"
            );
        }
    }
}
