//! What the optimizer stages have in common: one vocabulary for why a stage stopped ([`Stop`],
//! after argmin's `TerminationReason`), one history type ([`History`]), one way to time a stage
//! ([`timed`]) and one way to write a settings struct whose defaults sit beside their fields
//! (`with_defaults!`, after clarabel's settings builder).
//!
//! The GA ([`super::ga`]) and the SCP ([`super::scp`]) both end with a [`Stop`], both record a
//! [`History`] (the GA its best cost per generation, the SCP its merit after each accepted step)
//! and both report through [`StageSummary`]. The stored form of a database entry does not change
//! with this vocabulary: the GA's stop is written with its own three codes ([`ga_stop_code`]),
//! the SCP's with [`Stop`]'s first five, in the order they always had (docs/decisions.md,
//! D101).

use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Why an optimizer stage stopped.
///
/// The variants' order is part of the database format (the SCP's status is stored as the
/// variant index): new variants go last.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Stop {
    /// The stage's convergence test passed (SCP: predicted decrease and defects below their
    /// tolerances).
    Converged,
    /// The prediction converged but the dynamics defects did not vanish (SCP).
    Infeasible {
        /// The l1 defect left.
        defect: f64,
    },
    /// The trust region fell below its smallest radius (SCP).
    TrustRegionCollapsed,
    /// The iteration budget was used up (GA: `max_generations`; SCP: `max_iterations`).
    IterationLimit,
    /// A subproblem solver failed (SCP: clarabel, three times in a row).
    SubproblemFailed {
        /// clarabel's status, e.g. `"MaxIterations"`.
        clarabel_status: String,
    },
    /// The best cost did not improve enough over the stall window (GA).
    Stalled,
    /// The best cost reached the target cost (GA: `fitness_limit`).
    TargetCostReached,
}

impl Stop {
    /// Whether the stage converged.
    pub fn is_converged(&self) -> bool {
        *self == Stop::Converged
    }
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Converged => write!(f, "converged"),
            Self::Infeasible { defect } => write!(f, "infeasible (defect {defect:.2e})"),
            Self::TrustRegionCollapsed => write!(f, "trust region collapsed"),
            Self::IterationLimit => write!(f, "iteration limit"),
            Self::SubproblemFailed { clarabel_status } => {
                write!(f, "subproblem failed (clarabel: {clarabel_status})")
            }
            Self::Stalled => write!(f, "stalled"),
            Self::TargetCostReached => write!(f, "target cost reached"),
        }
    }
}

/// A stage's cost after each of its iterations: the GA's best cost per generation (the
/// initial population first, non-increasing thanks to the elites), the SCP's merit `J` after
/// each accepted step.
pub type History = Vec<f64>;

/// What every optimizer stage reports, whatever else it carries.
pub trait StageSummary {
    /// Why it stopped.
    fn stop(&self) -> &Stop;
    /// Its iterations: GA generations after the initial population, SCP subproblems.
    fn iterations(&self) -> usize;
    /// Its cost history, where it keeps one (a stored GA report does not).
    fn history(&self) -> &[f64];
}

/// Runs `f` and measures it: the value and the wall-clock seconds it took. The one place the
/// stages' times come from (not stored in databases: they are not reproducible).
pub fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let start = Instant::now();
    let value = f();
    (value, start.elapsed().as_secs_f64())
}

/// The stored codes of the GA's stop (the database format's `GaStop`): only the three ways a
/// GA run ends, in their stored order.
pub mod ga_stop_code {
    use super::Stop;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    enum GaStop {
        MaxGenerations,
        Stall,
        FitnessLimit,
    }

    /// Writes a GA's stop; a stop no GA run gives is an error.
    pub fn serialize<S: Serializer>(stop: &Stop, s: S) -> Result<S::Ok, S::Error> {
        let code = match stop {
            Stop::IterationLimit => GaStop::MaxGenerations,
            Stop::Stalled => GaStop::Stall,
            Stop::TargetCostReached => GaStop::FitnessLimit,
            other => {
                return Err(serde::ser::Error::custom(format!(
                    "a GA run does not stop with `{other}`"
                )))
            }
        };
        code.serialize(s)
    }

    /// The GA stop's name in the output schema (docs/output-schema.md, `ga.stop`), which keeps
    /// the GA's own words: `max_generations`, `stall`, `fitness_limit`; another stop by its
    /// [`Stop`] name.
    pub fn name(stop: &Stop) -> String {
        match stop {
            Stop::IterationLimit => "max_generations".into(),
            Stop::Stalled => "stall".into(),
            Stop::TargetCostReached => "fitness_limit".into(),
            other => format!("{other}"),
        }
    }

    /// Reads a GA's stop.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Stop, D::Error> {
        Ok(match GaStop::deserialize(d)? {
            GaStop::MaxGenerations => Stop::IterationLimit,
            GaStop::Stall => Stop::Stalled,
            GaStop::FitnessLimit => Stop::TargetCostReached,
        })
    }
}

/// Declares a settings struct whose every field has its default beside it
/// (`pub field: Type = default,`): the struct, its [`Default`] and, in each field's
/// documentation, the default's text. Nothing else writes the defaults.
macro_rules! with_defaults {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                $(#[$field_meta:meta])*
                pub $field:ident : $ty:ty = $default:expr
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $(
                $(#[$field_meta])*
                #[doc = ""]
                #[doc = concat!("Default: `", stringify!($default), "`.")]
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self {
                    $($field: $default,)*
                }
            }
        }
    };
}
pub(crate) use with_defaults;

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Deserialize, Debug, PartialEq)]
    struct GaOnly {
        #[serde(with = "ga_stop_code")]
        stop: Stop,
    }

    #[test]
    fn a_ga_stop_keeps_its_stored_code_and_a_foreign_one_is_refused() {
        let cfg = bincode::config::standard();
        for (stop, code) in [
            (Stop::IterationLimit, 0u8),
            (Stop::Stalled, 1),
            (Stop::TargetCostReached, 2),
        ] {
            let v = GaOnly { stop };
            let bytes = bincode::serde::encode_to_vec(&v, cfg).unwrap();
            assert_eq!(bytes, [code]);
            let (back, _): (GaOnly, usize) =
                bincode::serde::decode_from_slice(&bytes, cfg).unwrap();
            assert_eq!(back, v);
        }
        let bad = GaOnly {
            stop: Stop::Converged,
        };
        assert!(bincode::serde::encode_to_vec(&bad, cfg).is_err());
    }

    #[test]
    fn the_scp_stops_keep_their_stored_indices() {
        let cfg = bincode::config::standard();
        let index = |s: &Stop| bincode::serde::encode_to_vec(s, cfg).unwrap()[0];
        assert_eq!(index(&Stop::Converged), 0);
        assert_eq!(index(&Stop::Infeasible { defect: 1.0 }), 1);
        assert_eq!(index(&Stop::TrustRegionCollapsed), 2);
        assert_eq!(index(&Stop::IterationLimit), 3);
        let failed = Stop::SubproblemFailed {
            clarabel_status: "MaxIterations".into(),
        };
        assert_eq!(index(&failed), 4);
    }

    with_defaults! {
        /// A test struct.
        #[derive(Debug, PartialEq)]
        pub struct Demo {
            /// A count.
            pub count: usize = 3,
            /// A ratio.
            pub ratio: f64 = 0.5,
        }
    }

    #[test]
    fn defaults_come_from_beside_the_fields() {
        assert_eq!(
            Demo::default(),
            Demo {
                count: 3,
                ratio: 0.5
            }
        );
        let (v, s) = timed(|| 7);
        assert_eq!(v, 7);
        assert!(s.is_finite() && s >= 0.0, "{s}");
    }
}
