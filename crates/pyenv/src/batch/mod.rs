//! K environments stepped together on one timeline of steps, the two timescales laid out on it.
//!
//! Each environment alternates between two kinds of step:
//!
//! - a **selection step**, at a slot's start: only the central AUV acts; its N flags are the team
//!   G(t) ([`uwsim::Env::begin_slot`]; an empty team lets the slot pass, [`uwsim::Env::pass_slot`]).
//!   Every reward is 0, except after a passed slot, whose outcome it reports;
//! - a **slice step**, T of them at most per slot: only the selected AUVs act (raw actions in
//!   [−1, 1]⁴, mapped by [`ActionMap`] exactly as the Rust learners map theirs); the AUVs get
//!   their low-level rewards, and at the slot's last slice the central AUV gets R_global.
//!
//! After any step, `active` says whose action the next step reads. The environments of a batch
//! may be at different kinds of step; each reads only its own active agents' actions. An episode
//! that ends is reset at once when `autoreset` is on (its next seed is its last plus K), so the
//! observations returned with `done` are those of the next episode's start.
//!
//! [`Options`] choose who plays the central AUV ([`Central`]: with a built-in rule its selection
//! steps are run inside the step that reaches them, so every step is a slice step) and what the
//! AUVs' raw actions are added to ([`FlightPrior`]). Each environment keeps the inputs it read
//! since its episode began (its trail), from which [`crate::snapshot`] rebuilds the batch.

use rand_chacha::ChaCha8Rng;
use uwsim::prior::{Actuator, FlightPrior};
use uwsim::vehicle::action::{ACTION_DIM, ActionMap};
use uwsim::{AuvAction, Env, LOW_OBS_DIM, Scenario, high_obs_dim};

use crate::central::{Central, delegation_rng};

mod outputs;

use outputs::slot_row;
pub use outputs::{Out, Outputs, SLOT_FIELDS, SlotEnd, SlotRow};

/// Who plays which part of a batch, and whether it restarts finished episodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Start the next episode at once when one ends (the vector env) or wait for a reset.
    pub autoreset: bool,
    /// Who picks the teams.
    pub central: Central,
    /// What the AUVs' raw actions are added to.
    pub prior: FlightPrior,
}

/// The inputs one environment read since its episode began: per step, the N team flags and the
/// N × 4 raw actions of the caller (both rows kept, whichever the step read).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trail {
    /// Team rows, N per step.
    pub teams: Vec<bool>,
    /// Raw action rows, N × 4 per step.
    pub raw_actions: Vec<f32>,
}

impl Trail {
    /// Steps recorded.
    pub fn steps(&self, num_auvs: usize) -> usize {
        self.teams.len() / num_auvs
    }

    fn clear(&mut self) {
        self.teams.clear();
        self.raw_actions.clear();
    }
}

/// K environments, their seeds and the kind of step each waits for.
#[derive(Debug, Clone)]
pub struct Batch {
    envs: Vec<Env>,
    actuator: Actuator,
    options: Options,
    seeds: Vec<u64>,
    rngs: Vec<ChaCha8Rng>,
    trails: Vec<Trail>,
    started: bool,
    actions: Vec<AuvAction>,
}

impl Batch {
    /// `num_envs` environments of `scenario` (already validated).
    pub fn new(scenario: Scenario, num_envs: usize, options: Options) -> Result<Self, String> {
        if num_envs == 0 {
            return Err("num_envs: must be at least 1".to_owned());
        }
        let env = Env::new(scenario.clone()).map_err(|e| e.to_string())?;
        let n = env.num_auvs();
        Ok(Self {
            envs: vec![env; num_envs],
            actuator: Actuator::new(ActionMap::new(&scenario), options.prior),
            options,
            seeds: vec![0; num_envs],
            rngs: vec![delegation_rng(0); num_envs],
            trails: vec![Trail::default(); num_envs],
            started: false,
            actions: vec![AuvAction::default(); n],
        })
    }

    /// The options the batch was built with.
    pub fn options(&self) -> Options {
        self.options
    }

    /// The scenario every environment runs.
    pub fn scenario(&self) -> &Scenario {
        self.envs[0].scenario()
    }

    /// Whether `reset` has been called.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Each environment's inputs since its episode began.
    pub fn trails(&self) -> &[Trail] {
        &self.trails
    }

    /// Environments K.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// AUVs N per environment.
    pub fn num_auvs(&self) -> usize {
        self.actions.len()
    }

    /// The environments (for inspection).
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// The seeds of the episodes running now, one per environment.
    pub fn seeds(&self) -> &[u64] {
        &self.seeds
    }

    /// Starts an episode in every environment, environment k from `seeds[k]`.
    pub fn reset(&mut self, seeds: &[u64], out: &mut Out<'_>) -> Result<(), String> {
        if seeds.len() != self.num_envs() {
            return Err(format!(
                "seeds: expected {} (one per environment), got {}",
                self.num_envs(),
                seeds.len()
            ));
        }
        self.restart_where(&vec![true; seeds.len()], seeds, out)?;
        self.started = true;
        Ok(())
    }

    /// Restarts the environments that `which` marks (K flags), environment k from `seeds[k]`;
    /// the others go on. The outputs hold every environment's observations.
    pub fn reset_where(
        &mut self,
        which: &[bool],
        seeds: &[u64],
        out: &mut Out<'_>,
    ) -> Result<(), String> {
        if !self.started {
            return Err("reset_where: reset first".to_owned());
        }
        self.restart_where(which, seeds, out)
    }

    /// Restarts the marked environments from their new seeds and writes every environment's
    /// observations (the part `reset` and `reset_where` share).
    fn restart_where(
        &mut self,
        which: &[bool],
        seeds: &[u64],
        out: &mut Out<'_>,
    ) -> Result<(), String> {
        let (k_envs, n) = (self.num_envs(), self.num_auvs());
        check_len("which", which.len(), k_envs)?;
        check_len("seeds", seeds.len(), k_envs)?;
        self.check_out(out)?;
        for k in 0..k_envs {
            clear_step(k, n, out);
            if which[k] {
                self.seeds[k] = seeds[k];
                self.restart(k, out)?;
            }
            self.write_observations(k, out);
        }
        Ok(())
    }

    /// Replays a batch's history into this fresh one: environment k restarts from `seeds[k]` and
    /// reads again the inputs of `trails[k]`, which rebuilds its state to the bit (the
    /// environments and the random delegation are deterministic functions of the two).
    pub fn replay(&mut self, seeds: &[u64], trails: Vec<Trail>) -> Result<(), String> {
        let (k_envs, n) = (self.num_envs(), self.num_auvs());
        check_len("seeds", seeds.len(), k_envs)?;
        check_len("trails", trails.len(), k_envs)?;
        let mut scratch = Outputs::new(k_envs, n);
        let out = &mut scratch.out();
        self.seeds.copy_from_slice(seeds);
        for (k, trail) in trails.into_iter().enumerate() {
            let steps = trail.steps(n);
            check_len(
                "trail actions",
                trail.raw_actions.len(),
                steps * n * ACTION_DIM,
            )?;
            self.restart(k, out)?;
            let rows = trail.teams.chunks_exact(n);
            for (team, raw) in rows.zip(trail.raw_actions.chunks_exact(n * ACTION_DIM)) {
                if self.envs[k].episode_done() {
                    return Err(format!(
                        "trail of environment {k}: steps past the episode's end"
                    ));
                }
                self.step_env(k, team, raw, out)?;
            }
            self.trails[k] = trail;
        }
        self.started = true;
        Ok(())
    }

    /// Starts environment k's episode from its seed: a fresh world, a fresh trail, and with a
    /// built-in central AUV its first team.
    fn restart(&mut self, k: usize, out: &mut Out<'_>) -> Result<(), String> {
        let seed = self.seeds[k];
        self.envs[k].reset(seed);
        self.rngs[k] = delegation_rng(seed);
        self.trails[k].clear();
        self.delegate(k, out)
    }

    /// One step of every environment: `selection` (K × N flags) is read where the central AUV is
    /// active, `raw_actions` (K × N × 4, in [−1, 1]) where AUVs are.
    pub fn step(
        &mut self,
        selection: &[bool],
        raw_actions: &[f32],
        out: &mut Out<'_>,
    ) -> Result<(), String> {
        let (k_envs, n) = (self.num_envs(), self.num_auvs());
        if !self.started {
            return Err("step: reset first".to_owned());
        }
        self.check_out(out)?;
        check_len("selection", selection.len(), k_envs * n)?;
        check_len("actions", raw_actions.len(), k_envs * n * ACTION_DIM)?;
        if let Some(k) = (0..k_envs).find(|&k| self.envs[k].episode_done()) {
            return Err(format!(
                "step: the episode of environment {k} is over (reset first)"
            ));
        }
        if let Some(i) = raw_actions.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "actions: environment {}, AUV {} has a non-finite value",
                i / (n * ACTION_DIM),
                (i / ACTION_DIM) % n
            ));
        }
        for k in 0..k_envs {
            let team = &selection[k * n..(k + 1) * n];
            let raw = &raw_actions[k * n * ACTION_DIM..(k + 1) * n * ACTION_DIM];
            self.trails[k].teams.extend_from_slice(team);
            self.trails[k].raw_actions.extend_from_slice(raw);
            self.step_env(k, team, raw, out)?;
        }
        Ok(())
    }

    /// One step of environment k (`team`: its N flags, `raw`: its N × 4 raw actions), without
    /// recording it in the trail; an episode that ends restarts when `autoreset` is on.
    pub(crate) fn step_env(
        &mut self,
        k: usize,
        team: &[bool],
        raw: &[f32],
        out: &mut Out<'_>,
    ) -> Result<(), String> {
        clear_step(k, self.num_auvs(), out);
        if self.envs[k].in_slot() {
            self.fly(k, out, raw)?;
        } else {
            self.select(k, out, team)?;
        }
        self.delegate(k, out)?;
        if self.envs[k].episode_done() {
            out.done[k] = true;
            if self.options.autoreset {
                self.seeds[k] = self.seeds[k].wrapping_add(self.num_envs() as u64);
                self.restart(k, out)?;
            }
        }
        self.write_observations(k, out);
        Ok(())
    }

    /// With a built-in central AUV, runs environment k's selection steps (and the slots they
    /// pass) until a slot is running or the episode is over; with a learned one, nothing.
    fn delegate(&mut self, k: usize, out: &mut Out<'_>) -> Result<(), String> {
        while !self.envs[k].episode_done() && !self.envs[k].in_slot() {
            let Some(team) = self.options.central.team(&self.envs[k], &mut self.rngs[k]) else {
                return Ok(());
            };
            self.select(k, out, &team)?;
        }
        Ok(())
    }

    /// The heuristic's decisions for the step each environment waits for
    /// ([`uwsim::heuristic`]): where the central AUV is active, its team (K × N flags, written to
    /// `selection`); where AUVs are, each selected AUV's action in raw units (K × N × 4, written
    /// to `raw_actions`, the inverse of the map [`Batch::step`] applies; with the heuristic flight
    /// prior that action is the prior itself, so its residual, 0, is written). The rest is left
    /// false and 0, as is everything of an environment whose episode is over.
    pub fn heuristic(
        &mut self,
        selection: &mut [bool],
        raw_actions: &mut [f32],
    ) -> Result<(), String> {
        let (k_envs, n) = (self.num_envs(), self.num_auvs());
        if !self.started {
            return Err("heuristic: reset first".to_owned());
        }
        check_len("selection", selection.len(), k_envs * n)?;
        check_len("actions", raw_actions.len(), k_envs * n * ACTION_DIM)?;
        selection.fill(false);
        raw_actions.fill(0.0);
        for (k, env) in self.envs.iter().enumerate() {
            if env.episode_done() {
                continue;
            }
            if !env.in_slot() {
                let team = uwsim::heuristic::heuristic_selection(env);
                selection[k * n..(k + 1) * n].copy_from_slice(&team);
                continue;
            }
            if self.options.prior == FlightPrior::Heuristic {
                continue;
            }
            uwsim::heuristic::heuristic_actions(env, &mut self.actions);
            let rows = raw_actions[k * n * ACTION_DIM..(k + 1) * n * ACTION_DIM]
                .chunks_exact_mut(ACTION_DIM);
            for (i, row) in rows.enumerate().filter(|&(i, _)| env.selection()[i]) {
                row.copy_from_slice(&self.actuator.map.raw(&self.actions[i]));
            }
        }
        Ok(())
    }

    /// Refuses output arrays of the wrong sizes.
    fn check_out(&self, out: &Out<'_>) -> Result<(), String> {
        let (k, n) = (self.num_envs(), self.num_auvs());
        check_len("out.high_obs", out.high_obs.len(), k * high_obs_dim(n))?;
        check_len("out.low_obs", out.low_obs.len(), k * n * LOW_OBS_DIM)?;
        check_len("out.rewards", out.rewards.len(), k * (n + 1))?;
        check_len("out.done", out.done.len(), k)?;
        check_len("out.active", out.active.len(), k * (n + 1))?;
        check_len("out.slot_end", out.slot_end.len(), k)?;
        check_len("out.slot", out.slot.len(), k * SLOT_FIELDS.len())
    }

    /// A selection step of environment k.
    fn select(&mut self, k: usize, out: &mut Out<'_>, team: &[bool]) -> Result<(), String> {
        let env = &mut self.envs[k];
        if team.iter().any(|&g| g) {
            env.begin_slot(team).map_err(|e| e.to_string())?;
            return Ok(());
        }
        env.pass_slot().map_err(|e| e.to_string())?;
        self.record_slot(k, out, SlotEnd::Passed);
        Ok(())
    }

    /// A slice step of environment k.
    fn fly(&mut self, k: usize, out: &mut Out<'_>, raw: &[f32]) -> Result<(), String> {
        let n = self.num_auvs();
        self.actuator.actions(&self.envs[k], raw, &mut self.actions);
        let env = &mut self.envs[k];
        let result = env.step(&self.actions).map_err(|e| e.to_string())?;
        let end = if result.terminated {
            SlotEnd::Delivered
        } else if result.truncated {
            SlotEnd::TimeLimit
        } else {
            SlotEnd::None
        };
        let row = &mut out.rewards[k * (n + 1)..(k + 1) * (n + 1)];
        for (r, &low) in row[1..].iter_mut().zip(env.rewards()) {
            *r = low as f32;
        }
        if end != SlotEnd::None {
            self.record_slot(k, out, end);
        }
        Ok(())
    }

    /// Reports the slot that environment k just finished: its outcome and R_global. A step that
    /// ends more than one slot (a built-in central AUV's passed slots run inside it) reports the
    /// first.
    fn record_slot(&self, k: usize, out: &mut Out<'_>, end: SlotEnd) {
        if out.slot_end[k] != SlotEnd::None as i8 {
            return;
        }
        let n = self.num_auvs();
        let w = SLOT_FIELDS.len();
        if let Some(o) = self.envs[k].slot_outcome() {
            out.slot[k * w..(k + 1) * w].copy_from_slice(&slot_row(o));
            out.rewards[k * (n + 1)] = o.high_reward as f32;
        }
        out.slot_end[k] = end as i8;
    }

    /// Copies environment k's observations and its active flags into the outputs.
    fn write_observations(&self, k: usize, out: &mut Out<'_>) {
        let env = &self.envs[k];
        let n = self.num_auvs();
        let (hd, ld) = (high_obs_dim(n), n * LOW_OBS_DIM);
        out.high_obs[k * hd..(k + 1) * hd].copy_from_slice(env.high_observation());
        out.low_obs[k * ld..(k + 1) * ld].copy_from_slice(env.low_observations());
        let active = &mut out.active[k * (n + 1)..(k + 1) * (n + 1)];
        let flying = env.in_slot();
        let caller_picks = self.options.central == Central::Learned;
        active[0] = caller_picks && !flying && !env.episode_done();
        for (a, &sel) in active[1..].iter_mut().zip(env.selection()) {
            *a = flying && sel;
        }
    }
}

/// Clears environment k's per-step outputs (N AUVs).
fn clear_step(k: usize, n: usize, out: &mut Out<'_>) {
    let w = SLOT_FIELDS.len();
    out.rewards[k * (n + 1)..(k + 1) * (n + 1)].fill(0.0);
    out.done[k] = false;
    out.slot_end[k] = SlotEnd::None as i8;
    out.slot[k * w..(k + 1) * w].fill(f32::NAN);
}

fn check_len(what: &str, got: usize, expected: usize) -> Result<(), String> {
    if got == expected {
        Ok(())
    } else {
        Err(format!("{what}: expected {expected} values, got {got}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A batch of `k` paper environments and arrays for its outputs.
    struct Rig {
        b: Batch,
        o: Outputs,
    }

    impl Rig {
        fn new(k: usize, autoreset: bool) -> Self {
            let options = Options {
                autoreset,
                ..Options::default()
            };
            let b = Batch::new(Scenario::default(), k, options).unwrap();
            let o = Outputs::new(k, b.num_auvs());
            Self { b, o }
        }

        fn reset(&mut self, seeds: &[u64]) -> &Outputs {
            self.b.reset(seeds, &mut self.o.out()).unwrap();
            &self.o
        }

        fn step(&mut self, team: &[bool], raw: &[f32]) -> Result<&Outputs, String> {
            self.b.step(team, raw, &mut self.o.out())?;
            Ok(&self.o)
        }
    }

    /// The column of the slot row named `name`.
    fn col(name: &str) -> usize {
        SLOT_FIELDS.iter().position(|f| *f == name).unwrap()
    }

    #[test]
    fn a_slot_is_one_selection_step_then_slices() {
        let mut r = Rig::new(1, false);
        assert_eq!(
            r.reset(&[3]).active,
            [true, false, false, false, false, false]
        );
        let team = [true, false, true, false, false];
        let out = r.step(&team, &[0.0; 20]).unwrap();
        assert_eq!(out.active, [false, true, false, true, false, false]);
        assert!(out.rewards.iter().all(|&x| x == 0.0));
        let mut slices = 0;
        loop {
            let out = r.step(&[false; 5], &[0.0; 20]).unwrap();
            slices += 1;
            if out.slot_end[0] != SlotEnd::None as i8 {
                assert_eq!(out.slot_end[0], SlotEnd::TimeLimit as i8);
                assert_eq!(out.slot[col("selected")], 2.0, "two AUVs selected");
                assert_eq!(out.rewards[0], out.slot[col("high_reward")]);
                assert!(out.active[0]);
                break;
            }
            assert!(out.slot[0].is_nan());
        }
        assert_eq!(slices, Scenario::default().episode.slices_per_slot);
    }

    #[test]
    fn an_empty_team_passes_the_slot() {
        let mut r = Rig::new(1, false);
        r.reset(&[3]);
        let out = r.step(&[false; 5], &[0.0; 20]).unwrap();
        assert_eq!(out.slot_end[0], SlotEnd::Passed as i8);
        assert!(out.active[0], "the next slot's selection");
        assert_eq!(r.b.envs()[0].slot(), 1);
    }

    #[test]
    fn autoreset_starts_the_next_seed() {
        let mut r = Rig::new(2, true);
        r.reset(&[10, 11]);
        let mut done = 0;
        while done == 0 {
            let out = r.step(&[false; 10], &[0.0; 40]).unwrap();
            done = out.done.iter().filter(|&&d| d).count();
        }
        assert_eq!(done, 2);
        assert_eq!(r.b.seeds(), [12, 13]);
        let mut fresh = Env::new(Scenario::default()).unwrap();
        assert_eq!(r.o.high_obs[..36], *fresh.reset(12));
    }

    /// The heuristic played through the batch (its raw actions mapped back by `step`) flies the
    /// episode the heuristic flies on a bare environment: the same teams, the same η.
    #[test]
    fn the_heuristic_plays_through_the_batch_as_on_a_bare_env() {
        use uwsim::heuristic::{heuristic_actions, heuristic_selection};
        let mut r = Rig::new(1, false);
        r.reset(&[5]);
        let (mut team, mut raw) = (vec![false; 5], vec![0.0f32; 20]);
        let (mut teams, mut eta) = (Vec::new(), Vec::new());
        while !r.b.envs()[0].episode_done() {
            r.b.heuristic(&mut team, &mut raw).unwrap();
            if r.b.envs()[0].in_slot() {
                assert!(team.iter().all(|&g| !g), "no team while flying");
                let selected = r.b.envs()[0].selection();
                let idle = raw.chunks_exact(ACTION_DIM).zip(selected);
                assert!(
                    idle.filter(|(_, s)| !**s)
                        .all(|(a, _)| a == [0.0; ACTION_DIM])
                );
            } else {
                assert!(raw.iter().all(|&x| x == 0.0), "no flight while selecting");
                teams.push(team.clone());
            }
            let out = r.step(&team, &raw).unwrap();
            if out.slot_end[0] != SlotEnd::None as i8 {
                assert_eq!(
                    out.slot[col("covert_fraction")],
                    1.0,
                    "covert in every slice"
                );
                eta.push(out.slot[col("efficiency_per_s")]);
            }
        }
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(5);
        let mut acts = vec![AuvAction::default(); 5];
        let mut covered = 0;
        for (slot, want) in teams.iter().enumerate() {
            assert_eq!(&heuristic_selection(&env), want, "slot {slot}");
            env.begin_slot(want).unwrap();
            while env.in_slot() {
                heuristic_actions(&env, &mut acts);
                env.step(&acts).unwrap();
            }
            let direct = env.slot_outcome().unwrap().efficiency_per_s;
            covered += usize::from(direct > 0.0);
            assert!(
                (f64::from(eta[slot]) - direct).abs() <= 1e-3 * direct,
                "slot {slot}: η {} through the batch, {direct} on the env",
                eta[slot]
            );
        }
        assert_eq!(teams.len(), Scenario::default().episode.slots_per_episode);
        assert!(
            covered >= teams.len() / 2,
            "only {covered} slots covered anything"
        );
        let e = r.b.heuristic(&mut team, &mut raw[..4]).unwrap_err();
        assert!(e.contains("actions"), "{e}");
    }

    /// The heuristic as the built-in central AUV and as the flight prior, with zero residuals,
    /// flies the episode that the caller flies by sending the heuristic's own decisions: every
    /// step is a slice step, and the slots end with the same outcomes.
    #[test]
    fn built_in_teams_and_the_prior_replay_the_heuristic() {
        let slots_of = |options: Options, scripted: bool| {
            let mut b = Batch::new(Scenario::default(), 1, options).unwrap();
            let mut o = Outputs::new(1, 5);
            b.reset(&[4], &mut o.out()).unwrap();
            let (mut team, mut raw) = (vec![false; 5], vec![0.0f32; 20]);
            let mut slots = Vec::new();
            while !b.envs()[0].episode_done() {
                if scripted {
                    b.heuristic(&mut team, &mut raw).unwrap();
                } else {
                    assert!(
                        !o.active[0],
                        "a built-in central AUV never waits for a team"
                    );
                }
                b.step(&team, &raw, &mut o.out()).unwrap();
                if o.slot_end[0] != SlotEnd::None as i8 {
                    slots.push(o.slot.clone());
                }
            }
            slots
        };
        let scripted = slots_of(Options::default(), true);
        let built_in = Options {
            central: Central::Heuristic,
            prior: FlightPrior::Heuristic,
            ..Options::default()
        };
        assert_eq!(slots_of(built_in, false), scripted);
        assert!(scripted.iter().any(|row| row[2] > 0.0), "some slot covered");
    }

    #[test]
    fn bad_input_is_refused() {
        let mut r = Rig::new(1, false);
        assert!(
            r.step(&[true; 5], &[0.0; 20])
                .unwrap_err()
                .contains("reset")
        );
        r.reset(&[1]);
        let e = r.step(&[true; 4], &[0.0; 20]).unwrap_err();
        assert!(e.contains("selection"), "{e}");
        r.step(&[true; 5], &[0.0; 20]).unwrap();
        let mut raw = [0.0; 20];
        raw[6] = f32::NAN;
        assert!(r.step(&[true; 5], &raw).unwrap_err().contains("AUV 1"));
        let mut small = Outputs::new(1, 4);
        assert!(r.b.step(&[true; 5], &[0.0; 20], &mut small.out()).is_err());
    }
}
