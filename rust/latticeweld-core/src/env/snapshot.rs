//! Exact snapshot of an env's mutable state (for pickle and deepcopy): one serde record,
//! [`EnvSnapshot`], sealed by [`crate::codec`] with the format version and a fingerprint of
//! the task and the options fixed at construction. A snapshot of another task or config,
//! a corrupted one, or one whose values are out of range is refused, and nothing changes.

use serde::{Deserialize, Serialize};

use super::config::{EnvConfig, OPTIONS};
use super::metrics::{Accumulator, Sections};
use super::observation::{Obs, ACT_DIM};
use super::outcome::Outcome;
use super::realism::Realism;
use super::Env;
use crate::codec::{self, Header};
use crate::error::{check_finite, Error, Result};
use crate::params::MISMATCH_COUNT;
use crate::plant::{Plant, State};
use crate::rng::Xoshiro256PlusPlus;
use crate::sensors::SensorNoise;
use crate::supervisor::{Odometry, Supervisor};

/// The snapshot format's version.
pub const SNAPSHOT_FORMAT: u32 = 4;

/// Everything an episode changes, and the episode's own option values.
#[derive(Serialize, Deserialize)]
struct EnvSnapshot {
    state: State,
    rng: [u64; 4],
    /// The plant's parameters the `mismatch` option perturbed this episode.
    mismatch: [f64; MISMATCH_COUNT],
    steps: u32,
    progress: f64,
    front: f64,
    acc: Accumulator,
    last_obs: Obs,
    last_torque: [f64; 3],
    last_action: [f32; ACT_DIM],
    odometry: Odometry,
    supervisor: Supervisor,
    sections: Sections,
    realism: Realism,
    done: bool,
    needs_reset: bool,
    keep_bead: bool,
    /// [`Outcome::code`].
    outcome: u8,
    /// Every option not fixed at construction, by name (so a snapshot restores its episode
    /// even after `set_options`), and the noise std devs.
    episode: Vec<(String, f64)>,
    noise: [f64; 7],
    /// The residual prior's state ([`super::ActionPrior::state_bytes`]).
    prior: Option<Vec<u8>>,
    bead: Vec<[f64; 3]>,
}

/// FNV-1a of the task's name, every option fixed at construction and the nominal parameters:
/// what a snapshot cannot change and must agree with.
pub fn fingerprint(config: &EnvConfig) -> u64 {
    let mut h = codec::fnv1a(config.task.name.as_bytes());
    for o in OPTIONS.iter().filter(|o| o.fixed) {
        h = codec::fnv1a_from(h, o.name.as_bytes());
        h = codec::fnv1a_from(h, &(o.get)(config).to_bits().to_le_bytes());
    }
    for (name, ..) in crate::params::FIELDS {
        let v = config.nominal.get(name).expect("FIELDS name real fields");
        h = codec::fnv1a_from(h, &v.to_bits().to_le_bytes());
    }
    h
}

fn header(config: &EnvConfig) -> Header {
    Header {
        format: SNAPSHOT_FORMAT,
        fingerprint: fingerprint(config),
    }
}

impl Env {
    pub fn snapshot(&self) -> Vec<u8> {
        let episode = OPTIONS
            .iter()
            .filter(|o| !o.fixed)
            .map(|o| (o.name.to_string(), (o.get)(&self.episode)))
            .collect();
        let record = EnvSnapshot {
            state: self.state,
            rng: self.rng.state(),
            mismatch: self.plant.params.mismatch_fields(),
            steps: self.steps,
            progress: self.progress,
            front: self.front,
            acc: self.acc.clone(),
            last_obs: self.last_obs,
            last_torque: self.last_torque,
            last_action: self.last_action,
            odometry: self.odometry,
            supervisor: self.supervisor,
            sections: self.sections.clone(),
            realism: self.realism.clone(),
            done: self.done,
            needs_reset: self.needs_reset,
            keep_bead: self.keep_bead,
            outcome: self.outcome.code(),
            episode,
            noise: self.episode.noise.words(),
            prior: self.prior.as_ref().map(|p| p.state_bytes()),
            bead: self.bead.clone(),
        };
        codec::seal(header(&self.config), &record)
    }

    /// Restores a snapshot of an env with the same config; on error nothing changes.
    pub fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let foreign = format!(
            "task {} with the same options fixed at construction and nominal params",
            self.config.task.name
        );
        let s: EnvSnapshot = codec::open("snapshot", header(&self.config), &foreign, bytes)?;
        let outcome = Outcome::from_code(s.outcome)?;
        let episode = self.episode_of(&s)?;
        s.check(&episode)?;
        let mut prior = self.prior.clone();
        match (prior.as_mut(), &s.prior) {
            (Some(p), Some(state)) => {
                // The episode's job settings first, then the prior's own state.
                p.reset(&episode);
                p.set_state_bytes(state)?;
            }
            (None, None) => {}
            _ => {
                return Err(Error::shape(
                    "snapshot prior",
                    "a residual prior's state exactly when the env has one",
                    "the other",
                ))
            }
        }
        let mut p = episode.nominal.clone();
        p.wheel_friction = episode.wheel_friction;
        p.slider_friction = episode.slider_friction;
        p.magnet_hold = episode.magnet_hold;
        for (slot, v) in p.mismatch_fields_mut().into_iter().zip(s.mismatch) {
            *slot = v;
        }
        let plant = Plant::new(p)?;
        let layout = (episode.task.layout)(&episode);
        self.path_length = layout.path.length();
        self.layout = layout;
        self.episode = episode;
        self.prior = prior;
        self.plant = plant;
        self.state = s.state;
        self.rng = Xoshiro256PlusPlus::from_state(s.rng);
        self.steps = s.steps;
        self.progress = s.progress;
        self.front = s.front;
        self.acc = s.acc;
        self.last_obs = s.last_obs;
        self.last_torque = s.last_torque;
        self.last_action = s.last_action;
        self.odometry = s.odometry;
        self.supervisor = s.supervisor;
        self.sections = s.sections;
        self.realism = s.realism;
        self.done = s.done;
        self.needs_reset = s.needs_reset;
        self.keep_bead = s.keep_bead;
        self.outcome = outcome;
        self.bead = s.bead;
        Ok(())
    }
}

impl EnvSnapshot {
    /// What the dynamics and the observation read is finite, and the delayed observations
    /// are as many as the episode's delay (none before the first step).
    fn check(&self, episode: &EnvConfig) -> Result<()> {
        check_finite("snapshot state", &self.state)?;
        check_finite("snapshot last_torque", &self.last_torque)?;
        let observations = std::iter::once(&self.last_obs).chain(&self.realism.pending);
        if observations.flatten().any(|v| !v.is_finite()) {
            return Err(Error::invalid(
                "snapshot observation",
                "a non-finite value",
                "finite numbers",
            ));
        }
        let pending = self.realism.pending.len();
        if pending != 0 && pending != episode.measurement_delay as usize {
            return Err(Error::shape(
                "snapshot pending observations",
                format!("the episode's delay, {}", episode.measurement_delay),
                pending,
            ));
        }
        Ok(())
    }
}

impl Env {
    /// This env's config with the snapshot's episode option values, each validated as
    /// `set_options` would, so an out-of-range snapshot is refused.
    fn episode_of(&self, s: &EnvSnapshot) -> Result<EnvConfig> {
        let mut episode = self.config.clone();
        let settable: Vec<_> = OPTIONS.iter().filter(|o| !o.fixed).collect();
        if s.episode.len() != settable.len()
            || settable
                .iter()
                .zip(&s.episode)
                .any(|(o, (n, _))| o.name != n)
        {
            return Err(Error::shape(
                "snapshot options",
                format!("the {} per-episode options of this version", settable.len()),
                format!("{} others", s.episode.len()),
            ));
        }
        for (spec, (name, v)) in settable.iter().zip(&s.episode) {
            if !spec.valid.holds(*v) {
                return Err(Error::invalid(
                    &format!("snapshot {name}"),
                    v,
                    &spec.valid.to_string(),
                ));
            }
            (spec.set)(&mut episode, *v);
        }
        for (name, v) in SensorNoise::NAMES.iter().zip(s.noise) {
            episode.noise.set(name, v)?;
        }
        episode.validate()?;
        Ok(episode)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::tasks::CORNER_TURN_V2;

    fn stepped() -> Env {
        let mut e = Env::new(EnvConfig::new(&CORNER_TURN_V2)).unwrap();
        e.reset(Some(3)).unwrap();
        for _ in 0..4 {
            e.step(&[0.1, 0.2, 0.0]).unwrap();
        }
        e
    }

    /// The env's snapshot, edited by `edit` and sealed again (a well-formed blob whose values
    /// are wrong): refused with a message containing `why`, and nothing changes.
    fn refused(edit: impl FnOnce(&mut EnvSnapshot), why: &str) {
        let mut e = stepped();
        let good = e.snapshot();
        let mut s: EnvSnapshot = codec::open("snapshot", header(&e.config), "", &good).unwrap();
        edit(&mut s);
        let err = e.restore(&codec::seal(header(&e.config), &s)).unwrap_err();
        assert!(err.to_string().contains(why), "{err}");
        assert_eq!(e.snapshot(), good);
    }

    #[test]
    fn well_formed_snapshots_with_wrong_values_are_refused() {
        refused(|s| s.state[4] = f64::NAN, "snapshot state");
        refused(|s| s.last_torque[0] = f64::INFINITY, "snapshot last_torque");
        refused(|s| s.last_obs[2] = f32::NAN, "snapshot observation");
        refused(|s| s.outcome = 200, "outcome");
        refused(|s| option(s, "v_ref").1 = -1.0, "snapshot v_ref");
        refused(|s| s.episode.truncate(2), "snapshot options");
        refused(
            |s| option(s, "v_ref").0 = "v_reff".into(),
            "snapshot options",
        );
        refused(|s| s.noise[0] = -0.5, "noise.x_s");
        refused(|s| s.prior = Some(vec![]), "snapshot prior");
        refused(
            |s| {
                s.realism
                    .pending
                    .push_back([0.0; crate::env::observation::MAX_OBS_DIM])
            },
            "snapshot pending observations",
        );
    }

    fn option<'a>(s: &'a mut EnvSnapshot, name: &str) -> &'a mut (String, f64) {
        s.episode.iter_mut().find(|(n, _)| n == name).unwrap()
    }
}
