//! Options set by name (the `OPTIONS` table), per call or per episode, and the
//! per-episode draws of `<name>_range` options.

use super::task_def::TaskDef;
use super::{ConfigValue, DrawRange, EnvConfig, OptionSpec, Valid, OPTIONS};
use crate::error::{Error, Result};

pub(super) fn option(name: &str) -> Result<&'static OptionSpec> {
    OPTIONS.iter().find(|o| o.name == name).ok_or_else(|| {
        let mut known: Vec<String> = OPTIONS.iter().map(|o| o.name.to_string()).collect();
        known.extend(
            OPTIONS
                .iter()
                .filter(|o| o.drawable)
                .map(|o| format!("{}_range", o.name)),
        );
        known.extend(["noise.<channel>".into(), "params.<field>".into()]);
        let known: Vec<&str> = known.iter().map(|s| s.as_str()).collect();
        Error::unknown(name, &known)
    })
}

impl EnvConfig {
    /// Sets one option by name. `noise.<channel>` sets one std dev; `params.<field>`
    /// overrides a nominal parameter; `<name>_range` draws the option per episode.
    /// Call [`EnvConfig::validate`] after the last change.
    pub fn set(&mut self, name: &str, value: &ConfigValue) -> Result<()> {
        let num = |v: &ConfigValue| match v {
            ConfigValue::Num(x) => Ok(*x),
            other => Err(Error::invalid(name, other, "a number")),
        };
        if let Some(channel) = name.strip_prefix("noise.") {
            return self.noise.set(channel, num(value)?);
        }
        if let Some(field) = name.strip_prefix("params.") {
            if matches!(field, "wheel_friction" | "slider_friction" | "magnet_hold") {
                return Err(Error::invalid(
                    name,
                    value,
                    &format!("not settable here: {field} acts on the plant, unknown to the nominal model; use the top-level option {field}"),
                ));
            }
            return self.nominal.set(field, num(value)?);
        }
        if let Some(base) = name.strip_suffix("_range") {
            let spec = option(base)
                .ok()
                .filter(|o| o.drawable)
                .ok_or_else(|| option(name).unwrap_err())?;
            let ConfigValue::Range(low, high) = *value else {
                return Err(Error::invalid(name, value, "a (low, high) pair"));
            };
            for v in [low, high] {
                if !spec.valid.holds(v) {
                    return Err(Error::invalid(
                        name,
                        format!("({low}, {high})"),
                        &format!("low <= high, both in {}", spec.valid),
                    ));
                }
            }
            if low > high {
                return Err(Error::invalid(
                    name,
                    format!("({low}, {high})"),
                    "low <= high",
                ));
            }
            self.draws.retain(|(n, _)| *n != spec.name);
            let rank = |n: &str| OPTIONS.iter().position(|o| o.name == n);
            let at = self
                .draws
                .iter()
                .position(|(n, _)| rank(n) > rank(spec.name))
                .unwrap_or(self.draws.len());
            self.draws.insert(at, (spec.name, DrawRange { low, high }));
            return Ok(());
        }
        let spec = option(name)?;
        let v = match (&spec.valid, value) {
            (Valid::Name(names), ConfigValue::Str(s)) => match names.iter().position(|n| n == s) {
                Some(i) => i as f64,
                None => {
                    return Err(Error::invalid(
                        name,
                        format!("'{s}'"),
                        &spec.valid.to_string(),
                    ))
                }
            },
            (Valid::Name(_), other) => {
                return Err(Error::invalid(name, other, &spec.valid.to_string()))
            }
            (_, v) => num(v)?,
        };
        if !spec.valid.holds(v) {
            return Err(Error::invalid(
                name,
                v,
                &format!("{} {}", spec.valid, spec.unit),
            ));
        }
        (spec.set)(self, v);
        Ok(())
    }

    /// Refuses one call that gives both an option and its `_range` (or one name twice): which
    /// of the two wins would depend on the path it came by.
    fn check_no_pair(pairs: &[(String, ConfigValue)]) -> Result<()> {
        for (i, (name, value)) in pairs.iter().enumerate() {
            let base = name.strip_suffix("_range").unwrap_or(name);
            if let Some((other, _)) = pairs[..i]
                .iter()
                .find(|(n, _)| n == name || n.strip_suffix("_range").unwrap_or(n) == base)
            {
                let rule = if other == name {
                    format!("{name} given once")
                } else {
                    format!("either {base} (a fixed value) or {base}_range (a per-episode draw), not both")
                };
                return Err(Error::invalid(name, value, &rule));
            }
        }
        Ok(())
    }

    /// Builds a config from name/value pairs over the task's defaults and validates it.
    pub fn from_pairs(task: &'static TaskDef, pairs: &[(String, ConfigValue)]) -> Result<Self> {
        Self::check_no_pair(pairs)?;
        let mut c = Self::new(task);
        for (k, v) in pairs {
            c.set(k, v)?;
        }
        c.validate()?;
        Ok(c)
    }

    /// A copy with `pairs` applied: the options that may change between episodes
    /// (every option not [`OptionSpec::fixed`], its `_range`, and `noise.<channel>`). Setting
    /// an option ends its draw. Validated.
    pub fn with_options(&self, pairs: &[(String, ConfigValue)]) -> Result<Self> {
        Self::check_no_pair(pairs)?;
        let mut c = self.clone();
        for (name, value) in pairs {
            let base = name.strip_suffix("_range").unwrap_or(name);
            if name.starts_with("params.") || option(base).is_ok_and(|o| o.fixed) {
                let mut changeable: Vec<String> = Vec::new();
                for o in OPTIONS.iter().filter(|o| !o.fixed) {
                    changeable.push(o.name.to_string());
                    if o.drawable {
                        changeable.push(format!("{}_range", o.name));
                    }
                }
                changeable.push("noise.<channel>".into());
                return Err(Error::Fixed {
                    name: name.clone(),
                    changeable: changeable.join(", "),
                });
            }
            c.set(name, value)?;
            if base == name.as_str() {
                c.draws.retain(|(n, _)| *n != base);
            }
        }
        c.validate()?;
        Ok(c)
    }

    /// The config of one episode: every `<name>_range` drawn uniformly, in order.
    pub fn draw_episode(&self, rng: &mut crate::rng::Xoshiro256PlusPlus) -> Self {
        use rand::Rng as _;
        let mut c = self.clone();
        for (name, r) in &self.draws {
            let v = if r.high > r.low {
                rng.random_range(r.low..=r.high)
            } else {
                r.low
            };
            (option(name).expect("draws name real options").set)(&mut c, v);
        }
        c
    }
}
