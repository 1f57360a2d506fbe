//! `hmappo bench`: the environment and learner hot paths measured on this machine, each after a
//! warm-up as the median of several timed repetitions.

use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};
use hrl::checkpoint::workload::CheckpointWorkload;
use hrl::config::Algo;
use hrl::workload::{AGENTS, ENVS, LearnerWorkload, MINIBATCH};
use serde::Serialize;
use uwsim::Scenario;
use uwsim::workload::SliceLoop;

use crate::args::BenchArgs;

/// Wall time a warm-up or one repetition aims at.
const TARGET: Duration = Duration::from_millis(300);

/// What `hmappo bench --json` prints.
#[derive(Debug, Serialize)]
pub struct BenchDoc {
    /// Environment throughput on one core, agent-slices per second (5 AUVs, all selected).
    pub env_agent_slices_per_s: f64,
    /// The same with one environment per thread on `threads` threads at once.
    pub env_agent_slices_per_s_all_cores: f64,
    /// One batched policy call (actor, sampling, critic) for 16 environments × 5 AUVs, µs.
    pub policy_step_us: f64,
    /// One PPO minibatch update of actor 64-64 and centralized critic 64-64, 512 rows, µs.
    pub ppo_update_us: f64,
    /// With `--checkpoint`: writing an H-MAPPO checkpoint of the paper's sizes, checksums
    /// included, ms (null without it).
    pub checkpoint_save_ms_hmappo: Option<f64>,
    /// Of which computing the checksums of its files (reading them back), ms.
    pub checkpoint_checksums_ms_hmappo: Option<f64>,
    /// With `--checkpoint`: writing a MADDPG checkpoint of the paper's sizes with full replay
    /// buffers, ms.
    pub checkpoint_save_ms_maddpg: Option<f64>,
    /// Of which computing the checksums of its files, ms.
    pub checkpoint_checksums_ms_maddpg: Option<f64>,
    /// burn backend the learner workload was built with.
    pub backend: &'static str,
    /// Threads of the all-cores measurement.
    pub threads: usize,
    /// Timed repetitions per measurement.
    pub repetitions: u64,
}

/// Iterations of `f` that take about [`TARGET`], found while warming up.
fn calibrate(f: &mut impl FnMut() -> Result<()>) -> Result<u64> {
    let mut iters = 1u64;
    loop {
        let t = Instant::now();
        for _ in 0..iters {
            f()?;
        }
        let took = t.elapsed();
        if took >= TARGET || iters >= 1 << 30 {
            let per = took.as_secs_f64() / iters as f64;
            return Ok(((TARGET.as_secs_f64() / per.max(1e-12)) as u64).max(1));
        }
        iters *= 2;
    }
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

/// Median seconds per call of `f` over `reps` repetitions, after a warm-up.
fn seconds_per_call(reps: u64, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    let iters = calibrate(&mut f)?;
    let mut per = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        for _ in 0..iters {
            f()?;
        }
        per.push(t.elapsed().as_secs_f64() / iters as f64);
    }
    Ok(median(per))
}

/// Agent-slices per second with one environment on each of `threads` threads.
fn env_rate(threads: usize, reps: u64) -> Result<f64> {
    let mut one = SliceLoop::new(Scenario::default(), 0)?;
    let n = one.num_auvs() as f64;
    let iters = calibrate(&mut || one.step().map(|_| ()).map_err(Into::into))?;
    let mut rates = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        std::thread::scope(|s| -> Result<()> {
            let handles: Vec<_> = (0..threads)
                .map(|k| {
                    s.spawn(move || -> Result<f64> {
                        let mut slices = SliceLoop::new(Scenario::default(), 1000 * k as u64)?;
                        let mut sink = 0.0;
                        for _ in 0..iters {
                            sink += slices.step()?;
                        }
                        Ok(sink)
                    })
                })
                .collect();
            for h in handles {
                std::hint::black_box(h.join().map_err(|_| anyhow!("a bench thread panicked"))??);
            }
            Ok(())
        })?;
        rates.push(threads as f64 * iters as f64 * n / t.elapsed().as_secs_f64());
    }
    Ok(median(rates))
}

/// Median milliseconds of a whole checkpoint save of `algo`, and of its checksum part alone
/// (the replay buffers hashed from memory, every other file read back and hashed), in a scratch
/// folder.
fn checkpoint_ms(w: &CheckpointWorkload, algo: Algo, reps: u64) -> Result<(f64, f64)> {
    let scratch = std::env::temp_dir().join(format!("hmappo-bench-{}", std::process::id()));
    let dir = scratch.join("checkpoint");
    let bytes = w.buffer_bytes();
    let save = seconds_per_call(reps, || w.save(algo, &dir).map_err(Into::into));
    let sums = save.and_then(|save| {
        let sums = seconds_per_call(reps, || {
            std::hint::black_box(w.checksum_work(algo, &dir, &bytes)?);
            Ok(())
        })?;
        Ok((save * 1e3, sums * 1e3))
    });
    let cleaned = std::fs::remove_dir_all(&scratch)
        .with_context(|| format!("cannot remove {}", scratch.display()));
    let sums = sums?;
    cleaned?;
    Ok(sums)
}

/// Runs `hmappo bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    let threads = args
        .threads
        .map(|t| t as usize)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let reps = args.repetitions;
    let say = |what: &str| {
        if !args.json {
            eprintln!("measuring {what} …");
        }
    };
    say("the environment on one core");
    let env_one = env_rate(1, reps)?;
    say(&format!("the environment on {threads} threads"));
    let env_all = env_rate(threads, reps)?;
    let mut w = LearnerWorkload::new(args.backend)?;
    say("the batched policy call");
    let policy = seconds_per_call(reps, || {
        std::hint::black_box(w.policy_step()?);
        Ok(())
    })?;
    say("the PPO minibatch update");
    let update = seconds_per_call(reps, || w.ppo_update().map(|_| ()).map_err(Into::into))?;
    let (mut hmappo_ms, mut maddpg_ms) = (None, None);
    if args.checkpoint {
        say("checkpoint writes");
        let ckpt = CheckpointWorkload::new()?;
        hmappo_ms = Some(checkpoint_ms(&ckpt, Algo::Hmappo, reps)?);
        maddpg_ms = Some(checkpoint_ms(&ckpt, Algo::Maddpg, reps)?);
    }
    let doc = BenchDoc {
        checkpoint_save_ms_hmappo: hmappo_ms.map(|m| m.0),
        checkpoint_checksums_ms_hmappo: hmappo_ms.map(|m| m.1),
        checkpoint_save_ms_maddpg: maddpg_ms.map(|m| m.0),
        checkpoint_checksums_ms_maddpg: maddpg_ms.map(|m| m.1),
        env_agent_slices_per_s: env_one,
        env_agent_slices_per_s_all_cores: env_all,
        policy_step_us: policy * 1e6,
        ppo_update_us: update * 1e6,
        backend: args.backend.name(),
        threads,
        repetitions: reps,
    };
    if args.json {
        println!("{}", serde_json::to_string(&doc)?);
    } else {
        println!(
            "median of {reps} repetitions after a warm-up; learner on {}",
            doc.backend
        );
        println!(
            "environment, one core:      {:>12.3e} agent-slices/s",
            doc.env_agent_slices_per_s
        );
        println!(
            "environment, {threads} threads:    {:>12.3e} agent-slices/s",
            doc.env_agent_slices_per_s_all_cores
        );
        println!(
            "policy step ({ENVS} envs x {AGENTS} AUVs): {:>8.1} µs",
            doc.policy_step_us
        );
        println!(
            "PPO update ({MINIBATCH} rows):        {:>8.1} µs",
            doc.ppo_update_us
        );
        for (name, ms) in [("H-MAPPO", hmappo_ms), ("MADDPG", maddpg_ms)] {
            let Some((save, sums)) = ms else { continue };
            println!(
                "{name} checkpoint write:  {save:>8.1} ms, of which checksums {sums:.1} ms ({:.1} %)",
                100.0 * sums / save
            );
        }
    }
    Ok(())
}
