//! Exact snapshot of an env's mutable state (for pickle and deepcopy), as f64 words
//! (integers and RNG words are bit-cast, so the round trip is exact). A header carries the
//! format version and a fingerprint of the task and the options fixed at construction, so a
//! snapshot of another task or config is refused, as is any non-finite word.

use super::config::{EnvConfig, OPTIONS};
use super::metrics::{Accumulator, Sections, ACC_WORDS, MAX_SECTIONS, SECTION_WORDS};
use super::observation::{ACT_DIM, MAX_OBS_DIM};
use super::outcome::Outcome;
use super::realism::{Realism, REALISM_WORDS};
use super::Env;
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::rng::Xoshiro256PlusPlus;
use crate::supervisor::{Odometry, Supervisor};

/// Words before the variable part: state, RNG, plant fields, steps, progress, accumulator,
/// observation, torque, action, odometry, flags, outcome, and the three variable lengths.
/// Words of the episode's options: every option not fixed at construction, then the noise
/// std devs (so a snapshot restores its episode even after `set_options`).
const EPISODE_WORDS: usize = OPTIONS.len() - FIXED_OPTIONS + 7;
const FIXED_OPTIONS: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < OPTIONS.len() {
        if OPTIONS[i].fixed {
            n += 1;
        }
        i += 1;
    }
    n
};

fn episode_words(episode: &EnvConfig) -> Vec<f64> {
    let mut out: Vec<f64> = OPTIONS
        .iter()
        .filter(|o| !o.fixed)
        .map(|o| (o.get)(episode))
        .collect();
    out.extend_from_slice(&episode.noise.words());
    out
}

/// `config` with the episode's option values from `words`; validated, so a corrupted
/// snapshot is refused.
fn episode_from_words(config: &EnvConfig, words: &[f64]) -> Result<EnvConfig> {
    let mut episode = config.clone();
    let settable = OPTIONS.iter().filter(|o| !o.fixed);
    for (spec, v) in settable.zip(words) {
        if !spec.valid.holds(*v) {
            return Err(Error::invalid(
                &format!("snapshot {}", spec.name),
                v,
                &spec.valid.to_string(),
            ));
        }
        (spec.set)(&mut episode, *v);
    }
    let noise = &words[words.len() - 7..];
    for (name, v) in crate::sensors::SensorNoise::NAMES.iter().zip(noise) {
        episode.noise.set(name, *v)?;
    }
    episode.validate()?;
    Ok(episode)
}

// Odometry (3), supervisor (3), sections, flags (3), outcome, lengths (3).
const FIXED: usize = 9
    + 4
    + 9
    + 3
    + ACC_WORDS
    + MAX_OBS_DIM
    + 3
    + ACT_DIM
    + 3
    + 3
    + SECTION_WORDS * MAX_SECTIONS
    + REALISM_WORDS
    + 3
    + 1
    + 3;

/// The snapshot format's version: the first word.
pub const SNAPSHOT_FORMAT: f64 = 2.0;
/// Version and fingerprint (two 32-bit halves, exact in f64).
const HEADER: usize = 3;
/// Where the RNG's bit-cast words sit after the header (they may read as NaN or inf).
const RNG_WORDS: std::ops::Range<usize> = HEADER + 9..HEADER + 13;

/// FNV-1a of the task's name, every option fixed at construction and the nominal parameters:
/// what a snapshot cannot change and must agree with.
pub fn fingerprint(config: &EnvConfig) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= *b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(config.task.name.as_bytes());
    for o in OPTIONS.iter().filter(|o| o.fixed) {
        eat(o.name.as_bytes());
        eat(&(o.get)(config).to_bits().to_le_bytes());
    }
    for (name, ..) in crate::params::FIELDS {
        let v = config.nominal.get(name).expect("FIELDS name real fields");
        eat(&v.to_bits().to_le_bytes());
    }
    h
}

impl Env {
    pub fn snapshot(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(HEADER + FIXED + 3 * self.bead.len() + 16);
        let fp = fingerprint(&self.config);
        out.extend_from_slice(&[
            SNAPSHOT_FORMAT,
            (fp >> 32) as f64,
            (fp & 0xffff_ffff) as f64,
        ]);
        out.extend_from_slice(&self.state);
        out.extend(self.rng.state().iter().map(|w| f64::from_bits(*w)));
        out.extend_from_slice(&self.plant.params.mismatch_fields());
        out.push(self.steps as f64);
        out.push(self.progress);
        out.push(self.front);
        out.extend_from_slice(&self.acc.to_words());
        out.extend(self.last_obs.iter().map(|v| *v as f64));
        out.extend_from_slice(&self.last_torque);
        out.extend(self.last_action.iter().map(|v| *v as f64));
        out.extend_from_slice(&[
            self.odometry.forward,
            self.odometry.lateral,
            self.odometry.elapsed,
        ]);
        out.extend_from_slice(&self.supervisor.to_words());
        out.extend_from_slice(&self.sections.to_words());
        out.extend_from_slice(&self.realism.to_words());
        out.extend_from_slice(&[
            self.done as u8 as f64,
            self.needs_reset as u8 as f64,
            self.keep_bead as u8 as f64,
        ]);
        out.push(self.outcome.code() as f64);
        let episode = episode_words(&self.episode);
        let prior = self
            .prior
            .as_ref()
            .map(|p| p.state_words())
            .unwrap_or_default();
        out.extend_from_slice(&[
            episode.len() as f64,
            prior.len() as f64,
            self.bead.len() as f64,
        ]);
        out.extend_from_slice(&episode);
        out.extend_from_slice(&prior);
        for b in &self.bead {
            out.extend_from_slice(b);
        }
        // The observations a measurement delay holds back: their number is the episode's delay.
        out.extend(self.realism.pending_words());
        out
    }

    /// Restores a snapshot of an env with the same config; on error nothing changes.
    pub fn restore(&mut self, s: &[f64]) -> Result<()> {
        self.check_header(s)?;
        let fixed = FixedWords::read(&s[HEADER..HEADER + FIXED])?;
        let var = &s[HEADER + FIXED..];
        let (n_episode, n_prior, n_bead) = fixed.lengths;
        if n_episode != EPISODE_WORDS || var.len() < n_episode + n_prior + 3 * n_bead {
            return Err(bad_snapshot(s, "lengths disagree"));
        }
        let episode = episode_from_words(&self.config, &var[..n_episode])?;
        // The delayed observations: none before the first reset, else the episode's delay.
        let bead_end = n_episode + n_prior + 3 * n_bead;
        let pending_len = var.len() - bead_end;
        if pending_len != 0 && pending_len != episode.measurement_delay as usize * MAX_OBS_DIM {
            return Err(bad_snapshot(s, "lengths disagree"));
        }
        let realism = Realism::from_words(&fixed.realism, &var[bead_end..]);
        let mut prior = self.prior.clone();
        match prior.as_mut() {
            Some(p) => {
                // The episode's job settings first, then the prior's own state.
                p.reset(&episode);
                p.set_state_words(&var[n_episode..n_episode + n_prior])?
            }
            None if n_prior > 0 => {
                return Err(bad_snapshot(
                    s,
                    "a residual prior's state for an env without one",
                ))
            }
            None => {}
        }
        let mut p = episode.nominal.clone();
        p.wheel_friction = episode.wheel_friction;
        p.slider_friction = episode.slider_friction;
        p.magnet_hold = episode.magnet_hold;
        for (slot, v) in p.mismatch_fields_mut().into_iter().zip(fixed.mismatch) {
            *slot = v;
        }
        let plant = Plant::new(p)?;
        let layout = (episode.task.layout)(&episode);
        self.bead = var[n_episode + n_prior..bead_end]
            .chunks(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        self.path_length = layout.path.length();
        self.layout = layout;
        self.episode = episode;
        self.prior = prior;
        self.plant = plant;
        self.realism = realism;
        fixed.apply(self);
        Ok(())
    }

    /// The format, the fingerprint of this env's config, and finite words outside the RNG's.
    fn check_header(&self, s: &[f64]) -> Result<()> {
        if s.len() < HEADER + FIXED {
            return Err(bad_snapshot(s, "too short"));
        }
        if s[0] != SNAPSHOT_FORMAT {
            let why = format!("format {SNAPSHOT_FORMAT}, this one says {}", s[0]);
            return Err(bad_snapshot(s, &why));
        }
        let fp = fingerprint(&self.config);
        if s[1] != (fp >> 32) as f64 || s[2] != (fp & 0xffff_ffff) as f64 {
            let why = format!(
                "of task {} with the same options fixed at construction and nominal params; this one is of another task or config",
                self.config.task.name
            );
            return Err(bad_snapshot(s, &why));
        }
        if let Some(i) = (0..s.len()).find(|i| !RNG_WORDS.contains(i) && !s[*i].is_finite()) {
            return Err(Error::invalid(
                &format!("snapshot word {i}"),
                s[i],
                "finite numbers (a corrupted snapshot)",
            ));
        }
        Ok(())
    }
}

fn bad_snapshot(s: &[f64], why: &str) -> Error {
    Error::shape(
        "snapshot",
        format!("a snapshot of this env's config ({why})"),
        format!("{} words", s.len()),
    )
}

/// The fixed-length part of a snapshot, in the order `Env::snapshot` writes it.
struct FixedWords {
    state: [f64; 9],
    rng: [u64; 4],
    mismatch: [f64; 9],
    steps: u32,
    progress: f64,
    front: f64,
    acc: Accumulator,
    last_obs: [f32; MAX_OBS_DIM],
    last_torque: [f64; 3],
    last_action: [f32; ACT_DIM],
    odometry: Odometry,
    supervisor: Supervisor,
    sections: Sections,
    realism: [f64; REALISM_WORDS],
    flags: [bool; 3],
    outcome: Outcome,
    lengths: (usize, usize, usize),
}

/// Reads consecutive words; the caller has checked the length.
struct Words<'a>(std::slice::Iter<'a, f64>);

impl Words<'_> {
    fn one(&mut self) -> f64 {
        *self.0.next().expect("length checked")
    }

    fn take<const N: usize>(&mut self) -> [f64; N] {
        std::array::from_fn(|_| self.one())
    }
}

impl FixedWords {
    fn read(words: &[f64]) -> Result<Self> {
        let mut w = Words(words.iter());
        let state = w.take::<9>();
        crate::error::check_finite("snapshot state", &state)?;
        Ok(Self {
            state,
            rng: w.take::<4>().map(f64::to_bits),
            mismatch: w.take(),
            steps: w.one() as u32,
            progress: w.one(),
            front: w.one(),
            acc: Accumulator::from_words(w.take()),
            last_obs: w.take::<MAX_OBS_DIM>().map(|v| v as f32),
            last_torque: w.take(),
            last_action: w.take::<ACT_DIM>().map(|v| v as f32),
            odometry: {
                let [forward, lateral, elapsed] = w.take();
                Odometry {
                    forward,
                    lateral,
                    elapsed,
                }
            },
            supervisor: Supervisor::from_words(w.take()),
            sections: Sections::from_words(&w.take::<{ SECTION_WORDS * MAX_SECTIONS }>()),
            realism: w.take(),
            flags: w.take::<3>().map(|v| v != 0.0),
            outcome: Outcome::from_code(w.one() as u8)?,
            lengths: (w.one() as usize, w.one() as usize, w.one() as usize),
        })
    }

    fn apply(self, env: &mut Env) {
        env.state = self.state;
        env.rng = Xoshiro256PlusPlus::from_state(self.rng);
        env.steps = self.steps;
        env.progress = self.progress;
        env.front = self.front;
        env.acc = self.acc;
        env.last_obs = self.last_obs;
        env.last_torque = self.last_torque;
        env.last_action = self.last_action;
        env.odometry = self.odometry;
        env.supervisor = self.supervisor;
        env.sections = self.sections;
        [env.done, env.needs_reset, env.keep_bead] = self.flags;
        env.outcome = self.outcome;
    }
}
