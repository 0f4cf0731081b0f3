//! Model parameters, modelled on rapier's `IntegrationParameters`: one `Default`
//! holding the paper's Table 1 values (SI units), every field documented with its
//! unit, default and source, and overridable by name. Each field is declared once
//! (`robot_params!`); the struct, the table and the accessors follow from it.

use crate::error::{Error, Result};

/// Whether a field must be strictly positive or may be zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    Positive,
    NonNegative,
}

/// Declares every field once: its doc, name, default, unit, bound, source, and whether the
/// env's `mismatch` option perturbs it. The struct, `Default`, [`FIELDS`], access by name
/// and the mismatch fields all follow, in declaration order.
macro_rules! robot_params {
    ($(
        $(#[doc = $doc:literal])+
        $name:ident = $default:expr, $unit:literal, $bound:ident, $source:literal, mismatch: $mismatch:literal;
    )+) => {
        /// Physical parameters of the robot (Jeon, Kim & Park 2002, Table 1) plus the
        /// sensor and torch geometry that the paper leaves implicit.
        #[derive(Clone, Debug, PartialEq)]
        pub struct RobotParams {
            $($(#[doc = $doc])+ pub $name: f64,)+
        }

        impl Default for RobotParams {
            fn default() -> Self {
                Self { $($name: $default,)+ }
            }
        }

        /// Name, unit, bound and source of every field, in declaration order.
        pub const FIELDS: &[(&str, &str, Bound, &str)] =
            &[$((stringify!($name), $unit, Bound::$bound, $source),)+];

        /// How many fields `mismatch` perturbs.
        pub const MISMATCH_COUNT: usize = 0 $(+ $mismatch as usize)+;

        impl RobotParams {
            fn slot(&mut self, name: &str) -> Option<&mut f64> {
                match name {
                    $(stringify!($name) => Some(&mut self.$name),)+
                    _ => None,
                }
            }

            /// Names of [`RobotParams::mismatch_fields_mut`], same order.
            pub const MISMATCH_FIELD_NAMES: [&'static str; MISMATCH_COUNT] = {
                let all = [$((stringify!($name), $mismatch),)+];
                let mut out = [""; MISMATCH_COUNT];
                let (mut i, mut k) = (0, 0);
                while i < all.len() {
                    if all[i].1 {
                        out[k] = all[i].0;
                        k += 1;
                    }
                    i += 1;
                }
                out
            };

            /// The fields the env's `mismatch` option perturbs per episode (masses,
            /// inertias, slider J and D, frictions), in declaration order (also the
            /// snapshot order).
            pub fn mismatch_fields_mut(&mut self) -> [&mut f64; MISMATCH_COUNT] {
                let mut fields: Vec<&mut f64> = Vec::with_capacity(MISMATCH_COUNT);
                $(if $mismatch { fields.push(&mut self.$name); })+
                match fields.try_into() {
                    Ok(array) => array,
                    Err(_) => unreachable!("MISMATCH_COUNT counts the same flags"),
                }
            }

            /// Values of [`RobotParams::mismatch_fields_mut`], same order.
            pub fn mismatch_fields(&self) -> [f64; MISMATCH_COUNT] {
                let mut copy = self.clone();
                copy.mismatch_fields_mut().map(|v| *v)
            }
        }
    };
}

robot_params! {
    /// Half track: distance from each driving wheel to the symmetry axis. m, default 0.1045, Table 1.
    b = 0.1045, "m", Positive, "Table 1", mismatch: false;
    /// Longitudinal offset of the rear compensating sensor behind P0 and of the front
    /// proximity sensor ahead of P0. m, default 0.105, Table 1 (`a`, undefined in the text: our reading).
    a = 0.105, "m", Positive, "Table 1 (meaning assumed)", mismatch: false;
    /// Distance from P0 (wheel-axle centre) to the mass centre Pc, ahead of P0. m, default 0.01, Table 1.
    d = 0.01, "m", Positive, "Table 1", mismatch: false;
    /// Driving-wheel radius. m, default 0.025, Table 1.
    r_w = 0.025, "m", Positive, "Table 1", mismatch: false;
    /// Slider pinion radius. m, default 0.02, Table 1.
    r_p = 0.02, "m", Positive, "Table 1", mismatch: false;
    /// Slider stroke: x_ts must stay in [0, l_ts]. m, default 0.3, Table 1.
    l_ts = 0.3, "m", Positive, "Table 1", mismatch: false;
    /// Seam-tracking sensor range; the reading saturates at l_s. m, default 0.1, Table 1.
    l_s = 0.1, "m", Positive, "Table 1", mismatch: false;
    /// Mass of the body without wheels and rotors. kg, default 16.9, Table 1.
    m_c = 16.9, "kg", Positive, "Table 1", mismatch: true;
    /// Mass of one driving wheel with its motor rotor. kg, default 0.3, Table 1.
    m_w = 0.3, "kg", Positive, "Table 1", mismatch: true;
    /// Body yaw inertia about the vertical axis through P0. kg m^2, default 0.2801, Table 1.
    i_c = 0.2801, "kg m^2", Positive, "Table 1", mismatch: true;
    /// Wheel-and-rotor inertia about a wheel diameter. kg m^2, default 3.75e-4, Table 1.
    i_m = 3.75e-4, "kg m^2", Positive, "Table 1", mismatch: true;
    /// Wheel-and-rotor inertia about the wheel axle. kg m^2, default 4.96e-4, Table 1.
    i_w = 4.96e-4, "kg m^2", Positive, "Table 1", mismatch: true;
    /// Slider rotor inertia J of eq (21). kg m^2 (printed "Nm/s^2"), default 100, Table 1.
    j_slider = 100.0, "kg m^2", Positive, "Table 1 (J)", mismatch: true;
    /// Slider viscous friction D of eq (21). N m s/rad (unit not printed), default 0.01, Table 1.
    d_slider = 0.01, "N m s/rad", NonNegative, "Table 1 (D)", mismatch: true;
    /// Horizontal reach of the inclined torch beyond the seam sensor's zero point: the tip is
    /// on the seam when x_s = l_torch. m, default 0.08 (= Table 2's x_s^d), our assumption.
    l_torch = table2::X_S_REF, "m", Positive, "assumption (Table 2 x_s^d)", mismatch: false;
    /// Range of the rear compensating distance sensor. m, default 0.4, our assumption.
    l_rear = 0.4, "m", Positive, "assumption", mismatch: false;
    /// Range of the front proximity sensor. m, default 0.5, our assumption.
    l_prox = 0.5, "m", Positive, "assumption", mismatch: false;
    /// Radius of the body's footprint circle about P0, for wall contact. m, default 0.15, our assumption.
    r_body = 0.15, "m", Positive, "assumption", mismatch: false;
    /// Viscous friction at each wheel axle (disturbance option). N m s/rad, default 0, our addition.
    wheel_friction = 0.0, "N m s/rad", NonNegative, "disturbance option", mismatch: true;
    /// Viscous friction on the slider rack (disturbance option), added to D. N s/m, default 0, our addition.
    slider_friction = 0.0, "N s/m", NonNegative, "disturbance option", mismatch: true;
    /// Holding force of §3.3's electric magnet on P0's forward motion while turning: the
    /// magnet's pull times the friction coefficient it creates (Coulomb friction with
    /// stiction, docs/model.md §8). N, default 0 (off), our addition.
    magnet_hold = 0.0, "N", NonNegative, "plant option (§3.3's magnet)", mismatch: false;
}

/// The paper's operating point (Table 2), used wherever the project means it: the
/// defaults of the env options, the controllers' gains and the §4 runs.
pub mod table2 {
    /// Reference weld speed, m/s.
    pub const V_REF: f64 = 0.0075;
    /// Turning offset x0: P0's distance from both walls at the turning point, m.
    pub const TURN_OFFSET: f64 = 0.255;
    /// Desired seam-sensor reading x_s^d, m (= the torch reach `l_torch`).
    pub const X_S_REF: f64 = 0.08;
}

impl RobotParams {
    /// Value of a field by name.
    pub fn get(&self, name: &str) -> Result<f64> {
        let mut copy = self.clone();
        copy.slot(name)
            .map(|v| *v)
            .ok_or_else(|| Error::unknown(name, &FIELDS.iter().map(|f| f.0).collect::<Vec<_>>()))
    }

    /// Sets a field by name after validating the value; on error `self` is unchanged.
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let bound = FIELDS
            .iter()
            .find(|f| f.0 == name)
            .map(|f| f.2)
            .ok_or_else(|| Error::unknown(name, &FIELDS.iter().map(|f| f.0).collect::<Vec<_>>()))?;
        check_value(name, value, bound)?;
        *self.slot(name).expect("FIELDS and slot agree") = value;
        Ok(())
    }

    /// Checks every field: finite, and positive (or non-negative where zero is meaningful).
    pub fn validate(&self) -> Result<()> {
        let mut copy = self.clone();
        for (name, _, bound, _) in FIELDS {
            let value = *copy.slot(name).expect("FIELDS and slot agree");
            check_value(name, value, *bound)?;
        }
        if self.l_torch >= self.l_s {
            return Err(Error::invalid(
                "l_torch",
                self.l_torch,
                "(0, l_s): the tip must be reachable inside the seam sensor's range",
            ));
        }
        Ok(())
    }

    /// Derived total mass m = m_c + 2 m_w (eq 6).
    pub fn total_mass(&self) -> f64 {
        self.m_c + 2.0 * self.m_w
    }

    /// Derived yaw inertia I = I_c + 2 m_w (b^2 + d^2) + 2 I_m (eq 6).
    pub fn total_inertia(&self) -> f64 {
        self.i_c + 2.0 * self.m_w * (self.b * self.b + self.d * self.d) + 2.0 * self.i_m
    }
}

fn check_value(name: &str, value: f64, bound: Bound) -> Result<()> {
    match bound {
        Bound::Positive if !(value.is_finite() && value > 0.0) => {
            Err(Error::invalid(name, value, "(0, inf), finite"))
        }
        Bound::NonNegative if !(value.is_finite() && value >= 0.0) => {
            Err(Error::invalid(name, value, "[0, inf), finite"))
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_table_1_and_valid() {
        let p = RobotParams::default();
        p.validate().unwrap();
        assert_eq!(p.m_c, 16.9);
        assert_eq!(p.i_w, 4.96e-4);
        assert!((p.total_mass() - 17.5).abs() < 1e-12);
    }

    #[test]
    fn every_field_is_reachable_by_name() {
        let mut p = RobotParams::default();
        for (name, ..) in FIELDS {
            let v = p.get(name).unwrap();
            p.set(name, v * 1.5 + 0.001).unwrap();
            assert_ne!(p.get(name).unwrap(), v, "{name}");
        }
    }

    #[test]
    fn invalid_values_name_the_field_and_leave_params_unchanged() {
        let mut p = RobotParams::default();
        let err = p.set("m_c", -1.0).unwrap_err().to_string();
        assert!(err.contains("m_c") && err.contains("(0, inf)"), "{err}");
        let err = p.set("i_w", f64::NAN).unwrap_err().to_string();
        assert!(err.contains("i_w"), "{err}");
        assert!(p.set("nope", 1.0).unwrap_err().to_string().contains("nope"));
        assert_eq!(p, RobotParams::default());
        p.d_slider = 0.0;
        p.validate().unwrap();
        p.b = 0.0;
        assert!(p.validate().unwrap_err().to_string().contains("b"));
    }

    #[test]
    fn mismatch_names_and_fields_agree_in_order() {
        assert_eq!(
            RobotParams::MISMATCH_FIELD_NAMES,
            [
                "m_c",
                "m_w",
                "i_c",
                "i_m",
                "i_w",
                "j_slider",
                "d_slider",
                "wheel_friction",
                "slider_friction"
            ]
        );
        for (i, name) in RobotParams::MISMATCH_FIELD_NAMES.iter().enumerate() {
            let mut p = RobotParams::default();
            p.set(name, 7.25).unwrap();
            assert_eq!(p.mismatch_fields()[i], 7.25, "{name}");
            *p.mismatch_fields_mut()[i] = 1.5;
            assert_eq!(p.get(name).unwrap(), 1.5, "{name}");
        }
    }
}
