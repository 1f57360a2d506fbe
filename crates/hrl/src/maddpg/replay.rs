//! MADDPG's replay buffer: a ring of joint transitions (every agent's observation, action and
//! reward, the next observations, which agents took part, and whether the state was terminal),
//! sampled uniformly. It is saved with the checkpoint so that a resumed run equals an
//! uninterrupted one.

use std::fs;
use std::io::{Read, Write};
use std::path::Path;

use rand::Rng;
use serde::{Deserialize, Serialize};

/// Widths of one joint transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TransitionShape {
    /// Agents N.
    pub agents: usize,
    /// Observation features per agent.
    pub obs_dim: usize,
    /// Action features per agent.
    pub action_dim: usize,
}

impl TransitionShape {
    fn widths(&self) -> [usize; 6] {
        let n = self.agents;
        // obs, actions, rewards, next obs, mask, not-done
        [
            n * self.obs_dim,
            n * self.action_dim,
            n,
            n * self.obs_dim,
            n,
            1,
        ]
    }
}

/// One joint transition to store (borrowed slices).
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// All agents' observations, `N × obs_dim`.
    pub obs: &'a [f32],
    /// All agents' actions (zeros for agents not taking part), `N × action_dim`.
    pub actions: &'a [f32],
    /// Each agent's reward.
    pub rewards: &'a [f32],
    /// All agents' next observations.
    pub next_obs: &'a [f32],
    /// 1 for agents taking part, 0 otherwise.
    pub mask: &'a [f32],
    /// Whether the next state is terminal (no bootstrap).
    pub terminal: bool,
}

/// A sampled minibatch, row-major, one row per transition.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    /// Rows in the batch.
    pub rows: usize,
    /// `rows × N·obs_dim`.
    pub obs: Vec<f32>,
    /// `rows × N·action_dim`.
    pub actions: Vec<f32>,
    /// `rows × N`.
    pub rewards: Vec<f32>,
    /// `rows × N·obs_dim`.
    pub next_obs: Vec<f32>,
    /// `rows × N`.
    pub mask: Vec<f32>,
    /// `rows`: 0 when the next state is terminal, else 1.
    pub not_done: Vec<f32>,
}

impl Batch {
    fn columns(&mut self) -> [&mut Vec<f32>; 6] {
        [
            &mut self.obs,
            &mut self.actions,
            &mut self.rewards,
            &mut self.next_obs,
            &mut self.mask,
            &mut self.not_done,
        ]
    }
}

/// The ring buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayBuffer {
    shape: TransitionShape,
    capacity: usize,
    len: usize,
    next: usize,
    /// The six columns of [`Batch`], each `capacity × width`.
    columns: [Vec<f32>; 6],
}

/// What the buffer's file says about itself.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    shape: TransitionShape,
    capacity: usize,
    len: usize,
    next: usize,
}

impl ReplayBuffer {
    /// An empty buffer holding at most `capacity` transitions.
    pub fn new(shape: TransitionShape, capacity: usize) -> Self {
        Self {
            shape,
            capacity,
            len: 0,
            next: 0,
            columns: shape
                .widths()
                .map(|w| Vec::with_capacity(w * capacity.min(1 << 16))),
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Stores `t`, overwriting the oldest transition once full.
    pub fn push(&mut self, t: &Transition) {
        let not_done = [if t.terminal { 0.0 } else { 1.0 }];
        let parts: [&[f32]; 6] = [t.obs, t.actions, t.rewards, t.next_obs, t.mask, &not_done];
        let widths = self.shape.widths();
        for ((col, part), w) in self.columns.iter_mut().zip(parts).zip(widths) {
            debug_assert_eq!(part.len(), w);
            if self.len < self.capacity {
                col.extend_from_slice(part);
            } else {
                col[self.next * w..(self.next + 1) * w].copy_from_slice(part);
            }
        }
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Fills `batch` with `rows` transitions drawn uniformly (with replacement) from `rng`.
    pub fn sample(&self, rows: usize, rng: &mut impl Rng, batch: &mut Batch) {
        let idx: Vec<usize> = (0..rows).map(|_| rng.random_range(0..self.len)).collect();
        batch.rows = rows;
        let widths = self.shape.widths();
        for ((out, col), w) in batch.columns().into_iter().zip(&self.columns).zip(widths) {
            out.clear();
            for &i in &idx {
                out.extend_from_slice(&col[i * w..(i + 1) * w]);
            }
        }
    }

    /// The buffer as [`save`](Self::save) writes it: a one-line JSON header, then the columns
    /// as little-endian f32.
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = Header {
            shape: self.shape,
            capacity: self.capacity,
            len: self.len,
            next: self.next,
        };
        let mut bytes = serde_json::to_vec(&header).unwrap_or_default();
        bytes.push(b'\n');
        let values: usize = self.columns.iter().map(Vec::len).sum();
        bytes.reserve(4 * values);
        for col in &self.columns {
            for x in col {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        bytes
    }

    /// Writes the buffer to `path` ([`to_bytes`](Self::to_bytes)) and syncs it.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let mut f = fs::File::create(path)?;
        f.write_all(&self.to_bytes())?;
        f.sync_all()
    }

    /// Reads a buffer written by [`save`](Self::save) and checks that it fits `shape` and
    /// `capacity`; the error says what does not fit.
    pub fn load(path: &Path, shape: TransitionShape, capacity: usize) -> Result<Self, String> {
        let bytes = fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
        let split = bytes
            .iter()
            .position(|&b| b == b'\n')
            .ok_or("no header line")?;
        let header: Header = serde_json::from_slice(&bytes[..split])
            .map_err(|e| format!("corrupted header: {e}"))?;
        if header.shape != shape || header.capacity != capacity {
            return Err(format!(
                "holds {:?} with capacity {}, the config wants {shape:?} with capacity {capacity}",
                header.shape, header.capacity
            ));
        }
        if header.len > capacity || header.next >= capacity.max(1) {
            return Err("corrupted header: length or position out of range".into());
        }
        let mut rest = &bytes[split + 1..];
        let mut buf = Self::new(shape, capacity);
        buf.len = header.len;
        buf.next = header.next;
        for (col, w) in buf.columns.iter_mut().zip(shape.widths()) {
            let mut raw = vec![0u8; header.len * w * 4];
            rest.read_exact(&mut raw)
                .map_err(|_| "truncated: fewer values than the header says".to_string())?;
            *col = raw
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect();
        }
        if !rest.is_empty() {
            return Err("corrupted: more values than the header says".into());
        }
        Ok(buf)
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;

    const SHAPE: TransitionShape = TransitionShape {
        agents: 2,
        obs_dim: 1,
        action_dim: 1,
    };

    fn push(buf: &mut ReplayBuffer, x: f32) {
        buf.push(&Transition {
            obs: &[x, x],
            actions: &[x, 0.0],
            rewards: &[x, x],
            next_obs: &[x + 1.0, x + 1.0],
            mask: &[1.0, 0.0],
            terminal: x > 2.5,
        });
    }

    #[test]
    fn ring_overwrites_the_oldest_and_samples_whole_rows() {
        let mut buf = ReplayBuffer::new(SHAPE, 3);
        for x in 0..5 {
            push(&mut buf, x as f32);
        }
        assert_eq!(buf.len(), 3);
        let mut b = Batch::default();
        buf.sample(64, &mut ChaCha8Rng::seed_from_u64(1), &mut b);
        let mut seen: Vec<f32> = b.obs.chunks(2).map(|r| r[0]).collect();
        seen.sort_by(f32::total_cmp);
        seen.dedup();
        assert_eq!(seen, vec![2.0, 3.0, 4.0]);
        for r in 0..b.rows {
            let x = b.obs[2 * r];
            assert_eq!(b.next_obs[2 * r], x + 1.0);
            assert_eq!(b.not_done[r], if x > 2.5 { 0.0 } else { 1.0 });
        }
    }

    #[test]
    fn save_and_load_round_trip_and_refuse_what_does_not_fit() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("replay.bin");
        let mut buf = ReplayBuffer::new(SHAPE, 4);
        for x in 0..6 {
            push(&mut buf, x as f32);
        }
        buf.save(&p).unwrap();
        assert_eq!(ReplayBuffer::load(&p, SHAPE, 4).unwrap(), buf);
        assert!(
            ReplayBuffer::load(&p, SHAPE, 5)
                .unwrap_err()
                .contains("capacity")
        );
        let bytes = fs::read(&p).unwrap();
        fs::write(&p, &bytes[..bytes.len() - 3]).unwrap();
        assert!(
            ReplayBuffer::load(&p, SHAPE, 4)
                .unwrap_err()
                .contains("truncated")
        );
    }
}
