//! Every model parameter under its MODEL.md §11 name, with its default, unit, source and allowed
//! range. The CLI's `--set name=value`, the FMU parameters and the JSON output all use these names.

use super::error::ModelError;
use std::fmt;

/// The elastic coupling of MODEL.md (S-8.5) / (S-8.5a).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElasticCoupling {
    /// (S-8.5): a nose-up bending raises the forebody and elevator incidence (FMU integer 1).
    #[default]
    Kinematic,
    /// (S-8.5a): the seed's Eq. (36) read with x as the beam coordinate (FMU integer 2).
    SeedLiteral,
}

impl ElasticCoupling {
    /// The name used by the CLI, the FMUs and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            ElasticCoupling::Kinematic => "kinematic",
            ElasticCoupling::SeedLiteral => "seed_literal",
        }
    }
    /// FMU integer encoding (1 = kinematic, 2 = seed_literal).
    pub fn as_int(self) -> i32 {
        match self {
            ElasticCoupling::Kinematic => 1,
            ElasticCoupling::SeedLiteral => 2,
        }
    }
    /// From the FMU's Integer parameter (0, 1, ...); None if out of range.
    pub fn from_int(v: i64) -> Option<Self> {
        match v {
            1 => Some(ElasticCoupling::Kinematic),
            2 => Some(ElasticCoupling::SeedLiteral),
            _ => None,
        }
    }
    /// From its name; None if unknown.
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "kinematic" | "1" => Some(ElasticCoupling::Kinematic),
            "seed_literal" | "2" => Some(ElasticCoupling::SeedLiteral),
            _ => None,
        }
    }
}

impl fmt::Display for ElasticCoupling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Allowed range of a real parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// Any finite value.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and >= 0.
    NonNegative,
    /// Finite, lo < value < hi.
    Open(f64, f64),
    /// Finite, lo <= value <= hi.
    Closed(f64, f64),
}

impl Range {
    /// Whether `v` is in the range (NaN never is).
    pub fn contains(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Range::Finite => true,
                Range::Positive => v > 0.0,
                Range::NonNegative => v >= 0.0,
                Range::Open(lo, hi) => v > lo && v < hi,
                Range::Closed(lo, hi) => v >= lo && v <= hi,
            }
    }
    /// The range in words, for error messages.
    pub fn describe(self) -> String {
        match self {
            Range::Finite => "a finite number".into(),
            Range::Positive => "a finite number > 0".into(),
            Range::NonNegative => "a finite number >= 0".into(),
            Range::Open(lo, hi) => format!("a number in ({lo}, {hi})"),
            Range::Closed(lo, hi) => format!("a number in [{lo}, {hi}]"),
        }
    }
}

/// Description of one real parameter.
#[derive(Debug, Clone, Copy)]
pub struct ParamInfo {
    /// The parameter's name (MODEL.md §11 in ASCII).
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Its default value (MODEL.md §11).
    pub default: f64,
    /// Its allowed values.
    pub range: Range,
    /// What it is.
    pub description: &'static str,
    /// Where its default comes from.
    pub source: &'static str,
}

macro_rules! real_params {
    ($( $field:ident : $unit:literal, $default:expr, $range:expr, $src:literal, $doc:literal; )*) => {
        /// The model parameters of MODEL.md §11 (nominal set by default).
        #[allow(non_snake_case)]
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        pub struct Params {
            $( #[doc = concat!($doc, " \\[", $unit, "\\]; source `", $src, "`")] pub $field: f64, )*
            /// Elastic coupling (S-8.5) kinematic (default) or (S-8.5a) seed_literal.
            pub elastic_coupling: ElasticCoupling,
            /// Number of bending modes kept, 0..=3 (0 = the rigid model). Default 3.
            pub modes: u8,
        }

        impl Default for Params {
            fn default() -> Self {
                Params { $( $field: $default, )* elastic_coupling: ElasticCoupling::Kinematic, modes: 3 }
            }
        }

        /// The real parameters, in declaration order.
        pub const REAL_PARAMS: &[ParamInfo] = &[
            $( ParamInfo { name: stringify!($field), unit: $unit, default: $default, range: $range,
                           description: $doc, source: $src }, )*
        ];

        impl Params {
            /// The value of a real parameter by name.
            pub fn get_real(&self, name: &str) -> Option<f64> {
                match name { $( stringify!($field) => Some(self.$field), )* _ => None }
            }
            fn real_mut(&mut self, name: &str) -> Option<&mut f64> {
                match name { $( stringify!($field) => Some(&mut self.$field), )* _ => None }
            }
        }
    };
}

real_params! {
    L_v: "m", 30.48, Range::Positive, "[S]", "total vehicle length";
    L_f: "m", 14.33, Range::Positive, "[S]", "forebody length";
    L_a: "m", 10.06, Range::Positive, "[S]", "aftbody length";
    tau1l: "rad", 0.10821041362364843, // 6.2 deg
    Range::Open(0.0, 0.7), "[S]", "lower forebody turn angle";
    tau1u: "rad", 0.05235987755982989, // 3 deg
    Range::Closed(0.0, 0.7), "[S]", "upper forebody turn angle";
    tau2: "rad", 0.25028021473598683, // 14.34 deg
    Range::Closed(0.0, 0.7), "[S]", "aftbody vertex angle";
    h_i: "m", 1.0, Range::Positive, "[S]", "engine inlet height (per metre of span)";
    A_d: "1", 1.0, Range::Positive, "[S]", "diffuser area ratio A2/A1";
    A_n: "1", 6.25, Range::Closed(1.0, 1.0e3), "[S]", "inner nozzle area ratio A_exit/A3";
    S_e: "m2/m", 1.58, Range::Positive, "[S], read per metre of span", "elevator area";
    x_e: "m", -25.9, Range::Finite, "[S]", "elevator aerodynamic centre, x (nose origin, forward)";
    z_e: "m", 1.1, Range::Finite, "[S], z down", "elevator aerodynamic centre, z (down)";
    x_cg: "m", -16.8, Range::Finite, "[S]", "centre of gravity, x (nose origin, forward)";
    z_cg: "m", 0.0, Range::Finite, "[S]", "centre of gravity, z (down)";
    z_T: "m", 2.548, Range::Finite, "[BD] Parker et al. 2007 (8.36 ft)", "thrust moment arm, positive below the CG";
    m: "kg/m", 2000.0, Range::Positive, "[S], literal per metre of span", "mass";
    I_yy: "kg.m2/m", 5.0e5, Range::Positive, "[S], literal per metre of span", "pitch moment of inertia";
    H_f: "J/kg", 119.789e6, Range::Positive, "[S]", "fuel heat of reaction";
    eta_c: "1", 0.9, Range::Closed(0.0, 1.0), "[S]", "combustion efficiency";
    c_p: "J/(kg.K)", 1004.832, Range::Positive, "[S]", "specific heat at constant pressure";
    f_st: "1", 0.0291, Range::Positive, "[S]", "stoichiometric fuel/air ratio";
    zeta: "1", 0.02, Range::NonNegative, "[S]", "modal damping ratio";
    omega1: "rad/s", 22.2, Range::Positive, "[S]", "1st bending mode frequency";
    omega2: "rad/s", 48.1, Range::Positive, "[S]", "2nd bending mode frequency";
    omega3: "rad/s", 94.8, Range::Positive, "[S]", "3rd bending mode frequency";
    R_E: "m", 6_371_000.0, Range::Positive, "[A]", "Earth radius for gravity and the v/(R_E+h) term";
    g0: "m/s2", 9.80665, Range::Positive, "[A]", "sea-level gravity in the equations of motion";
    m_modal: "kg/m", 0.0, Range::NonNegative, "[A], 0 means equal to m", "mass used for the modal normalisation";
}

/// Names of the non-real parameters (set with [`Params::set`] from a string).
pub const DISCRETE_PARAMS: &[&str] = &["elastic_coupling", "modes"];

impl Params {
    /// The rigid model: the nominal set with `modes = 0`.
    pub fn rigid() -> Self {
        Params { modes: 0, ..Params::default() }
    }

    /// All parameter names accepted by [`Params::set`].
    pub fn names() -> impl Iterator<Item = &'static str> {
        REAL_PARAMS.iter().map(|p| p.name).chain(DISCRETE_PARAMS.iter().copied())
    }

    /// Set a real parameter, checking its range. On error nothing changes.
    pub fn set_real(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        let info = REAL_PARAMS.iter().find(|p| p.name == name).ok_or_else(|| unknown(name))?;
        if !info.range.contains(value) {
            return Err(ModelError::InvalidParameter {
                name: name.into(),
                value: value.to_string(),
                allowed: format!("{} ({})", info.range.describe(), info.unit),
            });
        }
        *self.real_mut(name).expect("listed parameter") = value;
        Ok(())
    }

    /// Set the number of bending modes (0..=3).
    pub fn set_modes(&mut self, modes: i64) -> Result<(), ModelError> {
        if !(0..=3).contains(&modes) {
            return Err(ModelError::InvalidParameter {
                name: "modes".into(),
                value: modes.to_string(),
                allowed: "an integer 0..3 (0 = rigid model)".into(),
            });
        }
        self.modes = modes as u8;
        Ok(())
    }

    /// Set any parameter from its textual value (`kinematic`, `3`, `-16.5`, ...).
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), ModelError> {
        match name {
            "elastic_coupling" => {
                self.elastic_coupling = ElasticCoupling::parse(value).ok_or_else(|| ModelError::InvalidParameter {
                    name: name.into(),
                    value: value.into(),
                    allowed: "kinematic (1) or seed_literal (2)".into(),
                })?;
                Ok(())
            }
            "modes" => {
                let v: i64 = value.trim().parse().map_err(|_| ModelError::InvalidParameter {
                    name: name.into(),
                    value: value.into(),
                    allowed: "an integer 0..3 (0 = rigid model)".into(),
                })?;
                self.set_modes(v)
            }
            _ => {
                if self.get_real(name).is_none() {
                    return Err(unknown(name));
                }
                let v: f64 = value.trim().parse().map_err(|_| ModelError::InvalidParameter {
                    name: name.into(),
                    value: value.into(),
                    allowed: "a number".into(),
                })?;
                self.set_real(name, v)
            }
        }
    }

    /// The modal normalisation mass of (S-8.2): `m_modal`, or `m` when `m_modal` is 0.
    pub fn modal_mass(&self) -> f64 {
        if self.m_modal > 0.0 { self.m_modal } else { self.m }
    }

    /// Nozzle/engine length L_n = L_v - L_f - L_a, MODEL.md (S-5.1).
    pub fn l_n(&self) -> f64 {
        self.L_v - self.L_f - self.L_a
    }

    /// Modal frequencies ω_i.
    pub fn omega(&self) -> [f64; 3] {
        [self.omega1, self.omega2, self.omega3]
    }

    /// Check every range and the cross-parameter conditions. Returns the first violation.
    pub fn validate(&self) -> Result<(), ModelError> {
        for info in REAL_PARAMS {
            let v = self.get_real(info.name).expect("listed");
            if !info.range.contains(v) {
                return Err(ModelError::InvalidParameter {
                    name: info.name.into(),
                    value: v.to_string(),
                    allowed: format!("{} ({})", info.range.describe(), info.unit),
                });
            }
        }
        if self.modes > 3 {
            return Err(ModelError::InvalidParameter {
                name: "modes".into(),
                value: self.modes.to_string(),
                allowed: "an integer 0..3".into(),
            });
        }
        if self.l_n() <= 0.0 {
            return Err(ModelError::InvalidParameter {
                name: "L_v - L_f - L_a".into(),
                value: self.l_n().to_string(),
                allowed: "the engine length L_n = L_v - L_f - L_a must be > 0".into(),
            });
        }
        if !(self.x_e <= 0.0 && self.x_e >= -self.L_v) {
            return Err(ModelError::InvalidParameter {
                name: "x_e".into(),
                value: self.x_e.to_string(),
                allowed: format!("the elevator must lie on the vehicle: -L_v ({}) <= x_e <= 0", -self.L_v),
            });
        }
        if self.tau2 + self.tau1u >= std::f64::consts::FRAC_PI_2 {
            return Err(ModelError::InvalidParameter {
                name: "tau2 + tau1u".into(),
                value: (self.tau2 + self.tau1u).to_string(),
                allowed: "the aft ramp inclination tau2 + tau1u must be < pi/2".into(),
            });
        }
        Ok(())
    }
}

fn unknown(name: &str) -> ModelError {
    ModelError::UnknownParameter { name: name.into(), known: Params::names().collect::<Vec<_>>().join(", ") }
}
