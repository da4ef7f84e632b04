//! A batch of independent rolling-task episodes stepped in parallel (rayon), writing into
//! caller-owned buffers. Episodes share nothing but the outline, so results are the same bit
//! for bit whatever the number of threads.

use crate::dynamics::Coords;
use crate::error::Error;
use crate::geometry::Plate;
use crate::params::Params;
use crate::task::{AsPrimitive, Episode, Observation, StepInfo, TaskConfig};
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

/// Names of the scalar diagnostics of an info row, in order.
pub const INFO_NAMES: [&str; 15] = [
    "mode",
    "gap",
    "contact_angle",
    "normal_force",
    "friction_force",
    "slip_velocity",
    "energy",
    "laps",
    "torque",
    "command",
    "impacts",
    "slip_starts",
    "lift_offs",
    "frictionless_impacts",
    "sim_error",
];
/// Where an info row's state begins: the values of [`INFO_NAMES`], then `q` (4 values: theta
/// [rad], R_c [m], varphi [rad], psi [rad]) and `qd` (their rates).
pub const INFO_STATE: usize = INFO_NAMES.len();
/// Number of diagnostic values per episode written by [`Batch::step`]: the scalars, `q`, `qd`.
pub const INFO_DIM: usize = INFO_STATE + 8;
/// Batches smaller than this are stepped on the calling thread.
const PARALLEL_FROM: usize = 64;
/// Chunks per thread a parallel step is cut into, taken by whichever thread is free.
const CHUNKS_PER_THREAD: usize = 16;

/// When a finished episode is reset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Autoreset {
    /// On the call after the one that ended it (that call's action is ignored).
    NextStep,
    /// At once; the last observation goes to `final_obs`.
    SameStep,
    /// Never; the caller resets, and stepping a finished episode is an error.
    Disabled,
}

/// One slot of the batch: an episode and its bookkeeping.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Slot {
    episode: Episode,
    steps: u64,
    done: bool,
}

impl Slot {
    /// Starts a new episode from the episode's own generator and writes its observation;
    /// `false` if the reset failed (the slot then stays done).
    fn restart<T: Copy>(&mut self, config: &TaskConfig, observation: Observation, obs: &mut [T]) -> bool
    where
        f64: AsPrimitive<T>,
    {
        let ok = self.episode.reset(config, None, None).is_ok();
        self.steps = 0;
        self.done = !ok;
        self.episode.observe(observation, obs);
        ok
    }
}

/// Per-episode output buffers of one step; each slice has one entry (or one row) per episode.
pub struct Buffers<'a, T> {
    /// Observations, `num_envs x obs_dim`.
    pub obs: &'a mut [T],
    /// Observation before an autoreset in the same step, `num_envs x obs_dim`.
    pub final_obs: &'a mut [T],
    /// Rewards.
    pub rewards: &'a mut [f64],
    /// Episode ended by dropping the ball.
    pub terminated: &'a mut [bool],
    /// Episode ended by the time limit.
    pub truncated: &'a mut [bool],
    /// This episode was reset during the step.
    pub reset: &'a mut [bool],
    /// Diagnostics, `num_envs x INFO_DIM` (see [`INFO_NAMES`], [`INFO_STATE`]).
    pub info: &'a mut [f64],
}

/// Output buffers a caller owns, sized for a batch; [`BufferSet::view`] lends them to
/// [`Batch::step`] (the Python binding writes into numpy arrays instead).
#[derive(Clone, Debug, PartialEq)]
pub struct BufferSet<T> {
    /// Observations, `num_envs x obs_dim`.
    pub obs: Vec<T>,
    /// Observations before an autoreset in the same step.
    pub final_obs: Vec<T>,
    /// Rewards.
    pub rewards: Vec<f64>,
    /// Episodes ended by dropping the ball.
    pub terminated: Vec<bool>,
    /// Episodes ended by the time limit.
    pub truncated: Vec<bool>,
    /// Episodes reset during the step.
    pub reset: Vec<bool>,
    /// Diagnostics, `num_envs x INFO_DIM`.
    pub info: Vec<f64>,
}

impl<T: Copy + Default> BufferSet<T> {
    /// Zeroed buffers for `num_envs` episodes with observations of `obs_dim` values.
    pub fn new(num_envs: usize, obs_dim: usize) -> Self {
        BufferSet {
            obs: vec![T::default(); num_envs * obs_dim],
            final_obs: vec![T::default(); num_envs * obs_dim],
            rewards: vec![0.0; num_envs],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
            reset: vec![false; num_envs],
            info: vec![0.0; num_envs * INFO_DIM],
        }
    }

    /// The buffers as [`Batch::step`] takes them.
    pub fn view(&mut self) -> Buffers<'_, T> {
        Buffers {
            obs: &mut self.obs,
            final_obs: &mut self.final_obs,
            rewards: &mut self.rewards,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            reset: &mut self.reset,
            info: &mut self.info,
        }
    }
}

/// How a batch is run (defaults: encoded observations, no time limit, NEXT_STEP autoreset,
/// one worker thread per core).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatchOptions {
    /// What episodes observe (default the encoded state).
    pub observation: Observation,
    /// Truncate episodes after this many steps.
    pub max_steps: Option<u64>,
    /// When finished episodes are reset.
    pub autoreset: Autoreset,
    /// Number of worker threads (None: one per core).
    pub threads: Option<usize>,
}

impl Default for BatchOptions {
    fn default() -> Self {
        BatchOptions {
            observation: Observation::Encoded,
            max_steps: None,
            autoreset: Autoreset::NextStep,
            threads: None,
        }
    }
}

/// A batch of episodes.
pub struct Batch {
    /// Everything but the worker threads: what a snapshot keeps.
    state: BatchParts,
    /// Threads stepping the batch, the caller's included (`threads` or one per core).
    thread_count: usize,
    /// Workers beside the calling thread, started at the first parallel step (None for good if
    /// they cannot be started: the batch then steps on the calling thread).
    pool: OnceLock<Option<rayon::ThreadPool>>,
}

/// Everything of a batch but its worker threads (see [`crate::snapshot`]).
#[derive(Clone, Serialize, Deserialize)]
pub(crate) struct BatchParts {
    config: TaskConfig,
    observation: Observation,
    max_steps: Option<u64>,
    autoreset: Autoreset,
    slots: Vec<Slot>,
    threads: Option<usize>,
}

impl Batch {
    pub(crate) fn parts(&self) -> BatchParts {
        self.state.clone()
    }

    pub(crate) fn from_parts(p: BatchParts) -> Result<Self, Error> {
        p.config.validate()?;
        if p.slots.is_empty() {
            return Err(Error::InvalidState("a batch snapshot without episodes".into()));
        }
        for slot in &p.slots {
            slot.episode.sim.check_restored()?;
        }
        Ok(Batch::assemble(p))
    }

    /// The batch of `parts`, its workers not started yet.
    fn assemble(state: BatchParts) -> Self {
        Batch { thread_count: thread_count(state.threads), state, pool: OnceLock::new() }
    }

    /// Task settings shared by all episodes.
    pub fn config(&self) -> &TaskConfig {
        &self.state.config
    }

    /// Replaces the task settings (for the episodes' next steps and resets) after checking them.
    pub fn set_config(&mut self, config: TaskConfig) -> Result<(), Error> {
        config.validate()?;
        self.state.config = config;
        Ok(())
    }
}

impl Clone for Batch {
    /// An identical copy (episodes, generators and bookkeeping) that starts its own workers.
    fn clone(&self) -> Self {
        Batch::assemble(self.parts())
    }
}

/// Threads that step a batch (the caller's included): `threads`, or one per core.
fn thread_count(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// The `thread_count - 1` workers beside the calling thread (`thread_count` >= 2).
fn thread_pool(thread_count: usize) -> Option<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new().num_threads(thread_count - 1).build().ok()
}

impl Batch {
    /// `num_envs` episodes with parameters `params` on `outline`, run as `options` say.
    pub fn new(
        num_envs: usize,
        params: Params,
        outline: Plate,
        config: TaskConfig,
        options: BatchOptions,
    ) -> Result<Self, Error> {
        let BatchOptions { observation, max_steps, autoreset, threads } = options;
        if num_envs == 0 || num_envs > 1 << 20 {
            return Err(Error::parameter("num_envs", num_envs as f64, "an integer in [1, 1048576]"));
        }
        if max_steps == Some(0) {
            return Err(Error::parameter("max_episode_steps", 0.0, ">= 1 or None"));
        }
        if threads.is_some_and(|t| t == 0 || t > 1024) {
            return Err(Error::parameter(
                "num_threads",
                threads.unwrap_or(0) as f64,
                "an integer in [1, 1024] or None",
            ));
        }
        let outline = Arc::new(outline);
        let episode = Episode::new(params, outline, &config)?;
        let slots = vec![Slot { episode, steps: 0, done: false }; num_envs];
        Ok(Batch::assemble(BatchParts { config, observation, max_steps, autoreset, slots, threads }))
    }

    /// Number of episodes.
    pub fn len(&self) -> usize {
        self.state.slots.len()
    }

    /// Whether the batch is empty (never: construction needs at least one episode).
    pub fn is_empty(&self) -> bool {
        self.state.slots.is_empty()
    }

    /// Length of one observation.
    pub fn obs_dim(&self) -> usize {
        self.state.config.obs_dim(self.state.observation)
    }

    /// What episodes observe.
    pub fn observation(&self) -> Observation {
        self.state.observation
    }

    /// The episode at `index`.
    pub fn episode(&self, index: usize) -> Result<&Episode, Error> {
        self.state.slots.get(index).map(|s| &s.episode).ok_or_else(|| self.out_of_range(index))
    }

    /// Writes every episode's observation of kind `kind`, row after row of
    /// `config().obs_dim(kind)` values: what an episode would observe in another mode than the
    /// batch's (the exact state beside the sensors, for a teacher that reads the state). Noise
    /// of the exact-state modes is drawn from the episodes' generators, as their own
    /// observations draw it.
    pub fn observe_as<T: Copy>(&mut self, kind: Observation, out: &mut [T]) -> Result<(), Error>
    where
        f64: AsPrimitive<T>,
    {
        let dim = self.state.config.obs_dim(kind);
        check_len("out", out.len(), dim * self.len())?;
        for (slot, row) in self.state.slots.iter_mut().zip(out.chunks_exact_mut(dim)) {
            slot.episode.observe(kind, row);
        }
        Ok(())
    }

    /// Writes the info row (`INFO_DIM` values) of episode `index` as a reset leaves it: the
    /// state's quantities, no step's torque or events.
    pub fn info(&self, index: usize, out: &mut [f64]) -> Result<(), Error> {
        check_len("info", out.len(), INFO_DIM)?;
        write_info(self.episode(index)?, &self.state.config, &StepInfo::default(), out);
        Ok(())
    }

    fn out_of_range(&self, index: usize) -> Error {
        Error::parameter("index", index as f64, &format!("an integer in [0, {})", self.state.slots.len()))
    }

    /// Resets episode `index` (seeded if `seed`, at `state` if given) and writes its observation
    /// (`obs_dim` values).
    pub fn reset<T: Copy>(
        &mut self,
        index: usize,
        seed: Option<u64>,
        state: Option<(Coords, Coords)>,
        obs: &mut [T],
    ) -> Result<(), Error>
    where
        f64: AsPrimitive<T>,
    {
        check_len("obs", obs.len(), self.obs_dim())?;
        if index >= self.state.slots.len() {
            return Err(self.out_of_range(index));
        }
        let (config, observation) = (&self.state.config, self.state.observation);
        let slot = &mut self.state.slots[index];
        slot.episode.reset(config, seed, state)?;
        slot.steps = 0;
        slot.done = false;
        slot.episode.observe(observation, obs);
        Ok(())
    }

    /// One control step of every episode under `actions` (one per episode); refuses buffers of
    /// the wrong length before stepping.
    pub fn step<T: Copy + Send>(&mut self, actions: &[f64], out: Buffers<'_, T>) -> Result<(), Error>
    where
        f64: AsPrimitive<T>,
    {
        let (n, dim) = (self.state.slots.len(), self.obs_dim());
        for (name, len, want) in [
            ("actions", actions.len(), n),
            ("obs", out.obs.len(), n * dim),
            ("final_obs", out.final_obs.len(), n * dim),
            ("rewards", out.rewards.len(), n),
            ("terminated", out.terminated.len(), n),
            ("truncated", out.truncated.len(), n),
            ("reset", out.reset.len(), n),
            ("info", out.info.len(), n * INFO_DIM),
        ] {
            check_len(name, len, want)?;
        }
        if self.state.autoreset == Autoreset::Disabled {
            if let Some(i) = self.state.slots.iter().position(|s| s.done) {
                return Err(Error::InvalidState(format!(
                    "episode {i} has ended and autoreset is disabled: reset it before stepping again"
                )));
            }
        }
        let settings = Settings {
            config: &self.state.config,
            dim: self.obs_dim(),
            observation: self.state.observation,
            max_steps: self.state.max_steps,
            autoreset: self.state.autoreset,
        };
        let part = Part { slots: &mut self.state.slots, actions, out };
        if part.slots.len() < PARALLEL_FROM || self.thread_count == 1 {
            part.run(&settings);
            return Ok(());
        }
        let Some(pool) = self.pool.get_or_init(|| thread_pool(self.thread_count)) else {
            part.run(&settings);
            return Ok(());
        };
        let threads = self.thread_count;
        // chunks handed out one at a time to whichever thread is free (the calling thread and
        // the workers): episodes in flight or slipping cost several times one rolling, and a
        // fixed split would leave one thread waiting for the other
        let size = part.slots.len().div_ceil(CHUNKS_PER_THREAD * threads);
        let mut chunks = Vec::with_capacity(CHUNKS_PER_THREAD * threads);
        let mut rest = part;
        while rest.slots.len() > size {
            let (head, tail) = rest.split_at(size, settings.dim);
            chunks.push(head);
            rest = tail;
        }
        chunks.push(rest);
        chunks.reverse();
        let queue = Mutex::new(chunks);
        let settings = &settings;
        let work = || loop {
            let next = queue.lock().unwrap_or_else(PoisonError::into_inner).pop();
            match next {
                Some(chunk) => chunk.run(settings),
                None => break,
            }
        };
        pool.in_place_scope(|scope| {
            for _ in 1..threads {
                scope.spawn(|_| work());
            }
            work();
        });
        Ok(())
    }
}

/// Refuses a buffer `name` of `len` entries where `want` are needed.
fn check_len(name: &str, len: usize, want: usize) -> Result<(), Error> {
    if len == want {
        Ok(())
    } else {
        Err(Error::parameter_msg(name, &format!("the buffer must have {want} entries, got {len}")))
    }
}

/// What every slot of a batch steps with.
struct Settings<'a> {
    config: &'a TaskConfig,
    dim: usize,
    observation: Observation,
    max_steps: Option<u64>,
    autoreset: Autoreset,
}

/// A contiguous range of slots with their actions and buffer rows.
struct Part<'a, T> {
    slots: &'a mut [Slot],
    actions: &'a [f64],
    out: Buffers<'a, T>,
}

impl<'a, T> Buffers<'a, T> {
    /// The buffers of the first `k` episodes and of the rest (`dim` observation entries each).
    fn split_at(self, k: usize, dim: usize) -> (Self, Self) {
        let Buffers { obs, final_obs, rewards, terminated, truncated, reset, info } = self;
        let (obs, final_obs) = (obs.split_at_mut(k * dim), final_obs.split_at_mut(k * dim));
        let (rewards, terminated) = (rewards.split_at_mut(k), terminated.split_at_mut(k));
        let (truncated, reset, info) =
            (truncated.split_at_mut(k), reset.split_at_mut(k), info.split_at_mut(k * INFO_DIM));
        (
            Buffers {
                obs: obs.0,
                final_obs: final_obs.0,
                rewards: rewards.0,
                terminated: terminated.0,
                truncated: truncated.0,
                reset: reset.0,
                info: info.0,
            },
            Buffers {
                obs: obs.1,
                final_obs: final_obs.1,
                rewards: rewards.1,
                terminated: terminated.1,
                truncated: truncated.1,
                reset: reset.1,
                info: info.1,
            },
        )
    }

    /// Episode `i`'s row of every buffer.
    fn row(&mut self, i: usize, dim: usize) -> Row<'_, T> {
        Row {
            obs: &mut self.obs[i * dim..(i + 1) * dim],
            final_obs: &mut self.final_obs[i * dim..(i + 1) * dim],
            reward: &mut self.rewards[i],
            terminated: &mut self.terminated[i],
            truncated: &mut self.truncated[i],
            reset: &mut self.reset[i],
            info: &mut self.info[i * INFO_DIM..(i + 1) * INFO_DIM],
        }
    }
}

/// One episode's row of the [`Buffers`].
struct Row<'a, T> {
    obs: &'a mut [T],
    final_obs: &'a mut [T],
    reward: &'a mut f64,
    terminated: &'a mut bool,
    truncated: &'a mut bool,
    reset: &'a mut bool,
    info: &'a mut [f64],
}

impl<'a, T: Copy> Part<'a, T> {
    fn split_at(self, k: usize, dim: usize) -> (Self, Self) {
        let (slots, actions) = (self.slots.split_at_mut(k), self.actions.split_at(k));
        let (head, tail) = self.out.split_at(k, dim);
        (Part { slots: slots.0, actions: actions.0, out: head }, Part { slots: slots.1, actions: actions.1, out: tail })
    }

    fn run(self, s: &Settings<'_>)
    where
        f64: AsPrimitive<T>,
    {
        let mut out = self.out;
        for (i, (slot, &action)) in self.slots.iter_mut().zip(self.actions).enumerate() {
            step_slot(slot, action, s, out.row(i, s.dim));
        }
    }
}

fn step_slot<T: Copy>(slot: &mut Slot, action: f64, settings: &Settings<'_>, row: Row<'_, T>)
where
    f64: AsPrimitive<T>,
{
    let Settings { config, observation, max_steps, autoreset, .. } = *settings;
    let Row { obs, final_obs, reward, terminated, truncated, reset, info } = row;
    *reset = false;
    if slot.done && autoreset == Autoreset::NextStep {
        let ok = slot.restart(config, observation, obs);
        write_info(&slot.episode, config, &StepInfo::default(), info);
        (*reward, *terminated, *truncated, *reset) = (0.0, !ok, false, true);
        return;
    }
    let step = slot.episode.step(config, action);
    slot.steps += 1;
    *reward = step.reward;
    *terminated = step.terminated;
    // as Gymnasium's TimeLimit: the time limit truncates even a step that also terminates
    *truncated = max_steps.is_some_and(|m| slot.steps >= m);
    slot.episode.observe(observation, obs);
    write_info(&slot.episode, config, &step, info);
    slot.done = *terminated || *truncated;
    if slot.done && autoreset == Autoreset::SameStep {
        final_obs.copy_from_slice(obs);
        slot.restart(config, observation, obs);
        *reset = true;
    }
}

fn write_info(episode: &Episode, config: &TaskConfig, step: &StepInfo, info: &mut [f64]) {
    let sim = &episode.sim;
    let values = [
        sim.modes().contact.code() as f64,
        sim.gap(),
        sim.contact_angle(),
        sim.normal_force(),
        sim.friction_force(),
        sim.slip_velocity(),
        sim.energy(),
        episode.laps(config),
        step.torque,
        episode.commanded_speed(config),
        step.impacts as f64,
        step.slip_starts as f64,
        step.lift_offs as f64,
        step.frictionless_impacts as f64,
        if step.failed { 1.0 } else { 0.0 },
    ];
    info[..INFO_STATE].copy_from_slice(&values);
    let (q, qd) = sim.state();
    info[INFO_STATE..INFO_STATE + 4].copy_from_slice(q.as_slice());
    info[INFO_STATE + 4..].copy_from_slice(qd.as_slice());
}
