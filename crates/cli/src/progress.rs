//! Progress display: an indicatif bar with ETA and live reward and η on a terminal, plain
//! periodic lines otherwise.

use std::io::IsTerminal;

use hrl::stats::EpisodeStats;
use indicatif::{ProgressBar, ProgressStyle};

/// Training progress on stderr.
pub struct Progress {
    bar: Option<ProgressBar>,
    total: u64,
    done: u64,
    last_line: u64,
}

impl Progress {
    /// A display for `total` episodes, `done` of them finished already.
    pub fn new(total: u64, done: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} episodes, ETA {eta} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b.set_position(done);
            b
        });
        Self {
            bar,
            total,
            done,
            last_line: done,
        }
    }

    /// Reports a finished round; `covert_multiplier` is the breach terms' multiplier after it,
    /// when covertness is a constraint (`train.covert_dual_lr`).
    pub fn update(&mut self, stats: &[EpisodeStats], covert_multiplier: Option<f64>) {
        self.done += stats.len() as u64;
        let n = stats.len().max(1) as f64;
        let high = stats.iter().map(|s| s.high_reward).sum::<f64>() / n;
        let low = stats.iter().map(|s| s.low_reward).sum::<f64>() / n;
        let efficiency = stats.iter().map(|s| s.efficiency).sum::<f64>() / n;
        let mut msg = format!("high {high:.3} low {low:.4} η {efficiency:.2e}/s");
        if let Some(lambda) = covert_multiplier {
            msg += &format!(" breach ×{lambda:.2}");
        }
        match &self.bar {
            Some(b) => {
                b.set_position(self.done);
                b.set_message(msg);
            }
            None => {
                let step = (self.total / 20).max(1);
                if self.done >= self.last_line + step || self.done >= self.total {
                    eprintln!("episode {}/{}: {msg}", self.done, self.total);
                    self.last_line = self.done;
                }
            }
        }
    }

    /// Closes the bar.
    pub fn finish(&self, wall_s: f64) {
        if let Some(b) = &self.bar {
            b.finish_with_message(format!("done in {wall_s:.1} s"));
        }
    }
}
