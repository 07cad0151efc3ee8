//! The flags of `--method plan` shared by `guide` and `compare`, and the lines that report its
//! plan and re-plans.

use rov_oc::plan::{MissionTime, Rung};
use rov_oc::scenario::plan::{PlanFlightLog, PlanOptions};

/// `--time`, `--rung`, `--no-replan`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlanArgs {
    /// Mission time (s) of `--method plan` (default: the time of least energy plus the cruise
    /// speed's price on time).
    #[arg(long, value_name = "T")]
    pub time: Option<f64>,
    /// How far `--method plan` refines its legs: `entries` (the route flown as the database's
    /// entries), `legs` (each leg its own OCP between the route's pass states) or `refined`
    /// (through the mission bound's pass states; default).
    #[arg(long, value_enum)]
    pub rung: Option<RungArg>,
    /// Fly `--method plan`'s plan without re-planning from the actual state.
    #[arg(long)]
    pub no_replan: bool,
}

/// The rungs of the plan, as flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RungArg {
    /// The route's legs flown as the database's entries (Algorithm 2's entries, no solve).
    Entries,
    /// Each leg its own OCP.
    Legs,
    /// Refined through the mission bound's pass states.
    Refined,
}

impl PlanArgs {
    /// The flags given, by name (refused with other methods).
    pub fn given(&self) -> Vec<&'static str> {
        [
            ("--time", self.time.is_some()),
            ("--rung", self.rung.is_some()),
            ("--no-replan", self.no_replan),
        ]
        .iter()
        .filter(|(_, on)| *on)
        .map(|(f, _)| *f)
        .collect()
    }

    /// The planner's options, `--time` checked.
    pub fn options(&self) -> Result<PlanOptions, String> {
        let time = match self.time {
            Some(t) if t.is_finite() && t > 0.0 => MissionTime::Given(t),
            Some(t) => return Err(format!("--time {t}: must be a number of seconds > 0")),
            None => MissionTime::Cruise,
        };
        Ok(PlanOptions {
            time,
            rung: match self.rung {
                Some(RungArg::Entries) => Rung::Entries,
                Some(RungArg::Legs) => Rung::Legs,
                Some(RungArg::Refined) | None => Rung::Refined,
            },
            replan: !self.no_replan,
        })
    }
}

/// The text lines on a plan and its re-plans.
pub fn plan_lines(l: &PlanFlightLog) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(f) = &l.fallback {
        out.push(format!("plan       {f}"));
    }
    if let (Some(t), Some(e), Some(r)) = (l.time, l.energy, l.rung) {
        out.push(format!(
            "plan       {t:.1} s, {e:.0} J planned ({r:?} rung)"
        ));
    }
    if !l.guidance.unplanned_legs.is_empty() {
        out.push(format!(
            "unplanned  legs {:?} flown by the line of sight",
            l.guidance.unplanned_legs
        ));
    }
    let counts: Vec<String> = l
        .guidance
        .counts()
        .iter()
        .filter(|(_, n, _)| *n > 0)
        .map(|(t, n, kept)| format!("{} {n} ({kept} kept the plan)", t.name()))
        .collect();
    let n = l.guidance.replans.len();
    out.push(if counts.is_empty() {
        "replans    0".to_string()
    } else {
        format!("replans    {n}: {}", counts.join(", "))
    });
    out
}
