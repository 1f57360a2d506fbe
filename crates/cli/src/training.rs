//! Training in a run folder: the loop of rounds, metrics rows, checkpoints at their period and
//! on Ctrl-C, resumption from the last checkpoint, and the convergence figure at the end. Used by
//! `hmappo train` and by every sweep point.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hrl::checkpoint;
use hrl::learner::{Learner, new_learner, resume_learner};

use crate::best_policy::{self, BestPolicy};
use crate::eval_curve::{self, EvalCurve};
use crate::metrics::{self, MetricsWriter};
use crate::plot;
use crate::progress::Progress;
use crate::settings::{InputError, Settings, create_out};

/// How a training run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// All configured episodes are done.
    Finished,
    /// Ctrl-C: a checkpoint was saved; the run continues with `--resume`.
    Interrupted,
}

/// Trains with `settings` in the run folder `out` (checked and locked by the caller), from scratch or
/// continuing its last checkpoint (`resume_run`), on a pool of `train.threads` threads.
pub fn train_in(out: &Path, settings: &Settings, resume_run: bool) -> Result<Outcome> {
    let threads = settings.train.thread_count();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .with_context(|| format!("cannot start {threads} threads"))?;
    pool.install(|| train_on_pool(out, settings, resume_run))
}

/// [`train_in`] on the current thread pool.
fn train_on_pool(out: &Path, settings: &Settings, resume_run: bool) -> Result<Outcome> {
    let ckpt_dir = out.join("checkpoint");
    let mut trainer = if resume_run {
        resume(&ckpt_dir, out, settings)?
    } else {
        create_out(out)?;
        let _ = std::fs::remove_file(out.join("metrics.csv"));
        best_policy::clear(out)?;
        new_learner(&settings.scenario, &settings.train)?
    };
    std::fs::write(out.join("config.toml"), toml::to_string(&settings)?)
        .with_context(|| format!("cannot write {}", out.join("config.toml").display()))?;
    let mut writer = MetricsWriter::open(&out.join("metrics.csv"))?;
    let resumed_at = resume_run.then(|| trainer.episodes_done());
    let mut evals = EvalCurve::open(out, settings, resumed_at)?;
    let mut best = BestPolicy::open(out, &settings.train, resume_run)?;
    let total = settings.train.episodes;
    let mut progress = Progress::new(total as u64, trainer.episodes_done() as u64);
    // The training time of the episodes a resumed checkpoint kept: `wall_s` counts on from it.
    let trained_before_s = metrics::trained_s(&out.join("metrics.csv"))?;
    let started = Instant::now();
    let every = settings.train.checkpoint_every;
    let first_episode = trainer.episodes_done();
    let interrupted = interrupt_flag();
    while !trainer.finished() {
        if interrupted.load(Ordering::SeqCst) {
            let done = trainer.episodes_done();
            trainer.save_checkpoint(&ckpt_dir)?;
            progress.finish(started.elapsed().as_secs_f64());
            eprintln!(
                "interrupted: checkpoint at episode {done} saved in {}; continue with --resume",
                ckpt_dir.display()
            );
            return Ok(Outcome::Interrupted);
        }
        let before = trainer.episodes_done();
        let stats = trainer.train_round().context("training stopped")?;
        let wall = trained_before_s + started.elapsed().as_secs_f64();
        let rows: Vec<String> = stats.iter().map(|s| metrics::row(s, wall)).collect();
        writer.append(&rows)?;
        progress.update(&stats, trainer.run().active_covert_multiplier());
        let done = trainer.episodes_done();
        // The evaluation comes before the checkpoint: a run stopped between the two resumes
        // from an earlier checkpoint and drops the row, which it then writes again.
        if let Some(curve) = evals
            .as_mut()
            .filter(|c| c.due(before, done, trainer.finished()))
        {
            let score = curve.record(trainer.as_ref())?;
            if let Some(b) = best.as_mut() {
                b.offer(score, trainer.as_ref())?;
            }
        }
        if done / every > before / every || trainer.finished() {
            trainer.save_checkpoint(&ckpt_dir)?;
        }
    }
    let wall = started.elapsed().as_secs_f64();
    progress.finish(wall);
    let evaluated = evals.map_or(String::new(), |c| {
        format!(" ({:.1} s of it evaluating)", c.spent_s)
    });
    eprintln!(
        "trained episodes {first_episode}..{total} in {wall:.1} s{evaluated}; run folder: {}",
        out.display()
    );
    finish_run(out, best.as_ref())?;
    Ok(Outcome::Finished)
}

/// The end of a finished run: the convergence figure from `metrics.csv` and `evals.csv`, and
/// where its best policy is when it kept one.
fn finish_run(out: &Path, best: Option<&BestPolicy>) -> Result<()> {
    let rows = metrics::read(&out.join("metrics.csv"))?;
    let column = |i: usize| rows.iter().map(|r| r[i]).collect::<Vec<f64>>();
    let curve = eval_curve::read(&out.join(eval_curve::FILE))?;
    plot::convergence(
        &out.join("figures").join("convergence"),
        &column(1),
        &column(2),
        &curve,
    )?;
    match best.map(|b| (b.best(), b.floor())) {
        Some((Some((eta, episode)), _)) => eprintln!(
            "best evaluation: episode {episode}, η {eta:.3e}/s; its policy is in {}",
            out.join(best_policy::DIR).display()
        ),
        Some((None, floor)) => eprintln!(
            "no evaluation reached the covert share {floor} (train.best_covert_floor): the run's policy is its last checkpoint"
        ),
        None => {}
    }
    Ok(())
}

/// A flag raised by Ctrl-C (SIGINT), installed once per process: the loop then saves a
/// checkpoint and stops cleanly between two rounds. If no handler can be installed, training
/// runs without one.
fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let raised = flag.clone();
        if ctrlc::set_handler(move || raised.store(true, Ordering::SeqCst)).is_err() {
            eprintln!(
                "warning: cannot catch Ctrl-C; an interrupted run resumes from its last checkpoint"
            );
        }
        flag
    })
    .clone()
}

/// Loads the last verified checkpoint of the run in `out`, checks it belongs to these settings,
/// and drops the metrics rows written after it. A checkpoint that cannot be used is bad input
/// (exit 2), named by the file at fault.
fn resume(ckpt: &Path, out: &Path, settings: &Settings) -> Result<Box<dyn Learner>> {
    let (learner, opened) = resume_learner(ckpt, &settings.scenario, &settings.train)
        .map_err(|e| InputError(format!("--resume: {e}")))?;
    opened.warnings.iter().for_each(|w| eprintln!("{w}"));
    let meta = opened.meta;
    let want = checkpoint::config_hash(&settings.scenario, &settings.train);
    if meta.config_hash != want {
        bail!(InputError(format!(
            "--resume: the checkpoint in {} was trained with other settings (hash {} vs {want}); resume with the run's own config.toml",
            ckpt.display(),
            meta.config_hash
        )));
    }
    metrics::truncate_to(&out.join("metrics.csv"), meta.episodes_done)?;
    Ok(learner)
}
