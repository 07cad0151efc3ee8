//! The one way to fly a scenario with a named guidance method: [`fly`] (docs/decisions.md,
//! D62). Every command (`guide`, `compare`, `bound`, `batch-missions`, `obstacles-batch`) and
//! every batch harness flies through it (`tests/architecture.rs` checks that they build no
//! guidance of their own).
//!
//! [`FlySettings`] says how: the [`Method`], the vehicle, the database (for the methods that
//! fly its entries), the navigation and Algorithm 2's distance constant. [`fly`] builds the
//! method's guidance from the scenario's settings, checks that the database was built for the
//! vehicle flown ([`Lookup::for_vehicle`], docs/decisions.md, D30: here and nowhere else),
//! flies it as [`fly_guidance`] does (wrapped in Algorithm 3 where the scenario has obstacles,
//! on the navigation asked for) and returns the [`Flight`]: the run, Algorithm 3's episodes,
//! how the final approach went and what the method logged ([`MethodLog`]).
//!
//! ## A new method
//!
//! Its guidance law in a file of its own in `src/guidance/`; a variant of [`Method`] with its
//! name; here, one arm of [`fly`]'s match that builds it from the scenario (with
//! [`FlySettings::lookup`] if it flies the database) and its [`MethodGuidance`] impl, which
//! says what it logged (a variant of [`MethodLog`] when that is more than the run).

use super::plan::{plan_settings, PlanFlightLog, PlanOptions};
use super::setup::{fly_guidance, RunError};
use super::{NavMode, Scenario};
use crate::db::format::Database;
use crate::db::lookup::{Lookup, LookupError};
use crate::guidance::approach::ApproachStatus;
use crate::guidance::avoid::Episode;
use crate::guidance::ilos::{
    PathGuidance, Steering, DEFAULT_ADAPTIVE_GAMMA, DEFAULT_INTEGRAL_KAPPA,
};
use crate::guidance::method::Method;
use crate::guidance::mission::MissionResult;
use crate::guidance::oc::{EntryUse, OcGuidance, OcLog, DEFAULT_DISTANCE_KAPPA};
use crate::guidance::path::LawKind;
use crate::guidance::plan::{PlanGuidance, PlanLog};
use crate::guidance::Guidance;
use crate::plan::turn::TurnModel;
use crate::plan::{plan_mission, PlanInputs};
use crate::vehicle::VehicleParams;

/// How a scenario is flown (module docs).
#[derive(Debug, Clone, Copy)]
pub struct FlySettings<'a> {
    /// The guidance method.
    pub method: Method,
    /// The vehicle flown (the plant, the autopilots' thruster geometry).
    pub vehicle: &'a VehicleParams,
    /// The database of the methods that fly its entries (OC); it must have been built for
    /// `vehicle`.
    pub db: Option<&'a Database>,
    /// What guidance and autopilots see: the true state or the EKF's estimate.
    pub nav: NavMode,
    /// Algorithm 2's distance constant `kappa > 1` (OC).
    pub kappa: f64,
    /// How the `plan` method plans.
    pub plan: PlanOptions,
}

impl<'a> FlySettings<'a> {
    /// `method` on `vehicle`, no database, the true state, `kappa` =
    /// [`DEFAULT_DISTANCE_KAPPA`].
    pub fn new(method: Method, vehicle: &'a VehicleParams) -> Self {
        Self {
            method,
            vehicle,
            db: None,
            nav: NavMode::Truth,
            kappa: DEFAULT_DISTANCE_KAPPA,
            plan: PlanOptions::default(),
        }
    }

    /// The same with the `plan` method's options `plan`.
    pub fn with_plan(self, plan: PlanOptions) -> Self {
        Self { plan, ..self }
    }

    /// The same with the database `db`.
    pub fn with_db(self, db: &'a Database) -> Self {
        Self {
            db: Some(db),
            ..self
        }
    }

    /// The same on the navigation `nav`.
    pub fn with_nav(self, nav: NavMode) -> Self {
        Self { nav, ..self }
    }

    /// The same with Algorithm 2's distance constant `kappa`.
    pub fn with_kappa(self, kappa: f64) -> Self {
        Self { kappa, ..self }
    }

    /// The same with another method.
    pub fn with_method(self, method: Method) -> Self {
        Self { method, ..self }
    }

    /// The database indexed for look-ups, refused unless it was built for the vehicle flown
    /// (docs/decisions.md, D30).
    pub fn lookup(&self) -> Result<Lookup<'a>, FlyError> {
        let db = self.db.ok_or(FlyError::NoDatabase(self.method))?;
        Ok(Lookup::for_vehicle(db, self.vehicle)?)
    }

    /// `kappa`, checked ([`check_kappa`]).
    pub fn distance_kappa(&self) -> Result<f64, FlyError> {
        check_kappa(self.kappa)
    }
}

/// Algorithm 2's distance constant checked: a finite number above 1.
pub fn check_kappa(kappa: f64) -> Result<f64, FlyError> {
    if kappa.is_finite() && kappa > 1.0 {
        Ok(kappa)
    } else {
        Err(FlyError::Kappa(kappa))
    }
}

/// Why a scenario could not be flown.
#[derive(Debug, thiserror::Error)]
pub enum FlyError {
    /// The run could not be set up ([`RunError`]).
    #[error(transparent)]
    Run(#[from] RunError),
    /// The database cannot be flown: built for another vehicle, or without a good entry.
    #[error(transparent)]
    Lookup(#[from] LookupError),
    /// The method flies a database's entries and none was given.
    #[error("the {0} method flies a database's entries: give it a database")]
    NoDatabase(Method),
    /// Algorithm 2's distance constant is not a number above 1.
    #[error("kappa {0}: must be a number greater than 1 (Algorithm 2)")]
    Kappa(f64),
    /// The `plan` method could not plan the mission.
    #[error(transparent)]
    Plan(#[from] crate::plan::PlanError),
}

/// What a method logged over a run, beyond the run itself.
#[derive(Debug, Clone, PartialEq)]
pub enum MethodLog {
    /// LOS, ILOS and ALOS: nothing beyond the run.
    Path,
    /// WPG-OC: the database entries flown, the fallbacks to LOS, the final leg's solution.
    Oc(OcLog),
    /// The planned method: its plan and its re-plans.
    Plan(PlanFlightLog),
}

impl MethodLog {
    /// The database entries flown, in order (none for path following).
    pub fn entries(&self) -> &[EntryUse] {
        match self {
            MethodLog::Path | MethodLog::Plan(_) => &[],
            MethodLog::Oc(l) => &l.uses,
        }
    }

    /// Where and why the method fell back to LOS.
    pub fn fallbacks(&self) -> &[String] {
        match self {
            MethodLog::Path | MethodLog::Plan(_) => &[],
            MethodLog::Oc(l) => &l.fallbacks,
        }
    }
}

/// A scenario flown by a method ([`fly`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// The method.
    pub method: Method,
    /// The run.
    pub result: MissionResult,
    /// Algorithm 3's avoidance episodes (none without obstacles).
    pub episodes: Vec<Episode>,
    /// How the final approach went (with `psi_f`, outside the pitch plane).
    pub approach: Option<ApproachStatus>,
    /// What the method logged.
    pub log: MethodLog,
}

/// What [`fly`] reads of a method's guidance after the run.
pub trait MethodGuidance: Guidance {
    /// How the final approach went, `None` without one.
    fn approach_status(&self) -> Option<ApproachStatus>;
    /// What the guidance logged.
    fn into_log(self) -> MethodLog;
}

impl MethodGuidance for PathGuidance {
    fn approach_status(&self) -> Option<ApproachStatus> {
        PathGuidance::approach_status(self)
    }

    fn into_log(self) -> MethodLog {
        MethodLog::Path
    }
}

impl MethodGuidance for OcGuidance<'_> {
    fn approach_status(&self) -> Option<ApproachStatus> {
        OcGuidance::approach_status(self)
    }

    fn into_log(self) -> MethodLog {
        MethodLog::Oc(OcGuidance::into_log(self))
    }
}

/// Fly `s` as `how` says (module docs).
pub fn fly(s: &Scenario, how: &FlySettings) -> Result<Flight, FlyError> {
    let follow = |law| s.path_guidance(Steering::Follow(law));
    match how.method {
        Method::Los => flown(s, how, s.path_guidance(Steering::Pursuit)),
        Method::Ilos => flown(
            s,
            how,
            follow(LawKind::Ilos {
                kappa: DEFAULT_INTEGRAL_KAPPA,
            }),
        ),
        Method::Alos => flown(
            s,
            how,
            follow(LawKind::Alos {
                gamma: DEFAULT_ADAPTIVE_GAMMA,
            }),
        ),
        Method::Oc => flown(s, how, s.oc_guidance(how.lookup()?, how.distance_kappa()?)),
        Method::Plan => fly_plan(s, how),
    }
}

/// Fly the guidance `g` of `how.method` through `s` and read what it logged.
pub(super) fn flown<G: MethodGuidance>(
    s: &Scenario,
    how: &FlySettings,
    g: G,
) -> Result<Flight, FlyError> {
    let f = fly_guidance(s, how.vehicle, g, how.nav)?;
    Ok(Flight {
        method: how.method,
        result: f.result,
        episodes: f.episodes,
        approach: f.guidance.approach_status(),
        log: f.guidance.into_log(),
    })
}

impl MethodGuidance for PlanGuidance {
    fn approach_status(&self) -> Option<ApproachStatus> {
        None
    }

    fn into_log(self) -> MethodLog {
        MethodLog::Plan(PlanFlightLog {
            time: None,
            energy: None,
            rung: None,
            fallback: None,
            guidance: PlanGuidance::into_log(self),
        })
    }
}

/// The `plan` method's flight of `s` (module docs of [`super::plan`]): plan the mission with
/// the database's turn energies, fly the plan; LOS outside the yaw plane.
pub fn fly_plan(s: &Scenario, how: &FlySettings) -> Result<Flight, FlyError> {
    // The vehicle check of the database (the turn energies are its entries').
    let lookup = how.lookup()?;
    let db = how.db.ok_or(FlyError::NoDatabase(how.method))?;
    let Some(mission) = s.plan_mission(how.vehicle) else {
        let mut f = flown(s, how, s.path_guidance(Steering::Pursuit))?;
        f.log = MethodLog::Plan(PlanFlightLog {
            time: None,
            energy: None,
            rung: None,
            fallback: Some(
                "the mission is not in the yaw plane, where plans are made: flown by LOS".into(),
            ),
            guidance: PlanLog::default(),
        });
        return Ok(f);
    };
    let o = how.plan;
    let settings = plan_settings(&o, how.nav);
    let turns = TurnModel::from_database(db);
    let inputs = PlanInputs {
        turns: &turns,
        entries: Some((&lookup, how.distance_kappa()?)),
    };
    let plan =
        plan_mission(&mission, how.vehicle, inputs, o.time, &settings).map_err(FlyError::Plan)?;
    let replan = o.replan.then(crate::plan::replan::ReplanSettings::default);
    let g = s.plan_guidance(&plan, how.vehicle, &settings, replan);
    let mut f = flown(s, how, g)?;
    if let MethodLog::Plan(l) = &mut f.log {
        (l.time, l.energy, l.rung) = (Some(plan.time()), Some(plan.energy()), Some(plan.rung));
    }
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One waypoint 100 deg to starboard, 30 m away: OC starts on an entry (a turn from rest).
    fn scenario() -> Scenario {
        Scenario::from_toml_str("[route]\nwaypoints = [[-5.0, 30.0]]\n", "s.toml").unwrap()
    }

    /// A method that flies the database needs one and a `kappa` above 1; each refusal says
    /// what is missing before anything is flown.
    #[test]
    fn oc_needs_a_database_and_a_kappa_above_one() {
        let v = VehicleParams::dst_r100_4();
        let how = FlySettings::new(Method::Oc, &v);
        let e = fly(&scenario(), &how).unwrap_err();
        assert!(matches!(e, FlyError::NoDatabase(Method::Oc)), "{e}");
        assert_eq!(
            e.to_string(),
            "the oc method flies a database's entries: give it a database"
        );
        let db = crate::db::embedded::default_database().unwrap();
        for k in [1.0, f64::NAN, -2.0] {
            let e = fly(&scenario(), &how.with_db(db).with_kappa(k)).unwrap_err();
            assert!(matches!(e, FlyError::Kappa(_)), "{k}: {e}");
        }
        assert_eq!(
            check_kappa(0.5).unwrap_err().to_string(),
            "kappa 0.5: must be a number greater than 1 (Algorithm 2)"
        );
    }

    /// Each method flies with its own log: the path-following ones none, OC its entries, the
    /// planned method its plan.
    #[test]
    fn every_method_flies_and_says_what_it_logged() {
        let v = VehicleParams::dst_r100_4();
        let db = crate::db::embedded::default_database().unwrap();
        let s = scenario();
        for m in Method::ALL {
            let f = fly(&s, &FlySettings::new(m, &v).with_db(db)).unwrap();
            assert_eq!(f.method, m);
            assert!(
                matches!(
                    f.result.outcomes[..],
                    [crate::guidance::WaypointOutcome::Reached { .. }]
                ),
                "{m}: {:?}",
                f.result.stop
            );
            match (&f.log, m.uses_database()) {
                (MethodLog::Oc(l), true) => assert!(!l.uses.is_empty(), "{m}: no entry flown"),
                // The yaw-plane scenario is planned: the plan's time and energy are logged and
                // the flight takes about the planned time.
                (MethodLog::Plan(l), true) => {
                    let planned = l.time.expect("a yaw-plane scenario is planned");
                    assert!(l.energy.is_some_and(|e| e > 0.0), "{m}: {l:?}");
                    assert!(l.fallback.is_none(), "{m}: {l:?}");
                    let flown = f.result.final_state.t;
                    assert!(
                        (flown - planned).abs() < 0.2 * planned,
                        "{flown} s, planned {planned} s"
                    );
                }
                (MethodLog::Path, false) => assert!(f.log.entries().is_empty()),
                (log, _) => panic!("{m}: {log:?}"),
            }
        }
    }
}
