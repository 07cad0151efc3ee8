//! Semantic checks of a database: the checksum proves that a file is the one that was written,
//! not that what was written makes sense (a payload edited by hand and checksummed again
//! decodes). Every file and the embedded databases are read through [`load`], which checks
//! what a file stores (format 4: per entry the commands, the energy and the optimizers'
//! reports; docs/decisions.md, D97), recomputes the rest by replaying the commands, and
//! refuses the first thing wrong, naming the file, the entry and the field.
//!
//! # Reading a file ([`load`]), in order
//!
//! 1. **Header**: the grid, the OCP, GA and SCP settings, the retry policy, the shard, the
//!    gains and the vehicle parameters are each valid (the checks of the files they come
//!    from), and the vehicle hash matches the parameters.
//! 2. **Every number is finite**, anywhere ([`super::walk`]).
//! 3. **Each stored entry**: index inside the grid, key matching it, entries sorted and unique,
//!    inside the shard; attempts within the retry policy; the GA seed one of the case's attempt
//!    seeds ([`case_seed`]); a failure with a reason; the reports' energies and costs
//!    non-negative, the GA schedule as long as the header's `n` says; as many commands as the
//!    header's mesh gives the grid cell's horizon ([`horizon`],
//!    [`ShootingSettings::intervals`](crate::ocp::transcription::ShootingSettings::intervals)),
//!    each within the thrust limits.
//! 4. **Each entry replayed** (in parallel): its commands flown again on the header's plant from
//!    the start of its grid cell ([`solution_of_stored`]: the function the build stores), which
//!    gives the full solution (boundary conditions, horizon, terminal state and errors, outcome,
//!    trajectory); its energy must be the stored one within [`REPLAY`], and a good entry must
//!    reach its target.
//!
//! The replay's cost is one simulation per entry at load time (`cargo bench --bench db_load`).
//! Its consequence: a change of the plant's numerics beyond [`REPLAY`] makes every database
//! built before it refused, with a message that says to rebuild it; a database whose guidance
//! would differ from what its plant now does is exactly what must not load.
//!
//! # A database in memory ([`check`])
//!
//! A database with full solutions (after a build) is checked as a file of format 3 was: the
//! same header and bookkeeping checks, the boundary conditions in the entry's grid cell (start
//! at the origin heading 0, target at `(d cos psi, d sin psi)` heading `psi`, Eq 5.27-5.28 in
//! NED; speeds the cell's or lowered to what the vehicle reaches, never raised), the horizon
//! and its mesh, a trajectory from 0 to `t_f` at increasing times, and every scalar of the
//! replay equal to the stored one within [`REPLAY`].
//!
//! What no check can pin down, because nothing stored depends on it (the optimizers' settings
//! and reports, the cost weights and terminal box, the gains, a failure's text), is left as
//! read: guidance does not use it.

use super::build::BuildConfig;
use super::container::{self, DbError};
use super::format::{
    case_seed, vehicle_hash, Database, Entry, EntryStatus, Header, StoredDatabase, StoredEntry,
};
use super::grid::Grid;
use super::walk;
use crate::input::Validate;
use crate::ocp::plant::Space;
use crate::ocp::problem::horizon;
use crate::ocp::problem::Problem;
use crate::ocp::scp::ScpReport;
use crate::ocp::solve::{solution_of_stored, GaReport, Outcome, Solution};
use crate::vehicle::thrusters::{ThrusterSet, Thrusts};
use rayon::prelude::*;
use std::path::Path;

/// Relative (and absolute, near zero) tolerance of values recomputed in closed form: times,
/// boundary conditions, terminal errors.
const CLOSE: f64 = 1e-9;

/// Relative tolerance (and absolute, near zero) of a replayed entry against the stored one.
/// The same build replays its own entries bit for bit; another platform's `sin`, `cos` and
/// `powf` may differ in the last bit, which a stable plant keeps far below this over a
/// manoeuvre. Anything beyond is a changed value or another plant.
pub const REPLAY: f64 = 1e-9;

/// Something wrong with a field: the field (dotted, relative to the entry or the header) and
/// why.
struct Bad {
    field: String,
    reason: String,
}

type Check = Result<(), Bad>;

fn bad(field: impl Into<String>, reason: impl Into<String>) -> Check {
    Err(Bad {
        field: field.into(),
        reason: reason.into(),
    })
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= CLOSE * (1.0 + a.abs().max(b.abs()))
}

/// `value` is `expected` to [`CLOSE`], else an error naming `field`.
fn expect_close(field: &str, value: f64, expected: f64, what: &str) -> Check {
    if close(value, expected) {
        Ok(())
    } else {
        bad(field, format!("{value} is not {what} ({expected})"))
    }
}

/// `v >= 0`, else an error naming `field`.
fn non_negative(field: &str, v: f64) -> Check {
    if v >= 0.0 {
        Ok(())
    } else {
        bad(field, format!("{v} is negative"))
    }
}

impl Database {
    /// Decode a file's bytes, check what it stores and recompute the rest ([`load`]); `source`
    /// names it in errors.
    pub fn from_bytes(bytes: &[u8], source: &str) -> Result<Self, DbError> {
        let db: bincode::serde::Compat<StoredDatabase> = container::decode(bytes, source)?;
        load(db.0, source)
    }

    /// Read a database file: a regular file of bounded size, decoded and checked.
    pub fn read(path: &Path) -> Result<Self, DbError> {
        let bytes = container::read_file_bytes(path)?;
        Self::from_bytes(&bytes, &path.display().to_string())
    }

    /// The semantic checks of this module on a database in memory (every number finite,
    /// every entry in its grid cell and consistent with the header, replayed): what a file
    /// stores is checked by [`load`], which recomputes the rest.
    pub fn check(&self, source: &str) -> Result<(), DbError> {
        check(self, source)
    }
}

/// A stored database checked and completed (module docs, "Reading a file"): the header and
/// every number, each entry's bookkeeping, reports and commands (one per interval of its
/// grid cell's horizon, within the thrust limits), then each entry replayed in parallel into
/// its full [`Solution`], whose energy must be the stored one within [`REPLAY`] and whose
/// outcome its status. The error names `file`, the entry and the field.
pub fn load(db: StoredDatabase, file: &str) -> Result<Database, DbError> {
    let at = |place: String, b: Bad| DbError::Inconsistent {
        file: file.to_string(),
        place,
        field: b.field,
        reason: b.reason,
    };
    let h = &db.header;
    let g = &h.grid;
    let place = |k: usize| match db.entries.get(k).map(|e| e.index) {
        Some(i) if i < g.len() => format!("entry {k} ({})", g.key_text(&g.key_of(i))),
        _ => format!("entry {k}"),
    };
    check_header(h).map_err(|b| at("header".into(), b))?;
    if let Some(path) = walk::find(&db, |x| !x.is_finite()) {
        let (entry, field) = split_entry(&path);
        let reason = "is not a finite number".to_string();
        let place = entry.map_or_else(|| "header".into(), place);
        return Err(at(place, Bad { field, reason }));
    }
    let cfg = BuildConfig::from_header(h);
    let mut problems = Vec::with_capacity(db.entries.len());
    for (k, e) in db.entries.iter().enumerate() {
        let previous = k.checked_sub(1).map(|p| db.entries[p].index);
        let problem = check_stored(h, &cfg, e, previous).map_err(|b| at(place(k), b))?;
        problems.push(problem);
    }
    let replayed: Vec<Result<Entry, Bad>> = (db.entries.par_iter().zip(&problems))
        .map(|(e, p)| replay_stored(p, e))
        .collect();
    let mut entries = Vec::with_capacity(replayed.len());
    for (k, r) in replayed.into_iter().enumerate() {
        entries.push(r.map_err(|b| at(place(k), b))?);
    }
    Ok(Database {
        header: db.header,
        entries,
    })
}

/// A stored entry's bookkeeping, reports and commands; the problem of its grid cell.
fn check_stored(
    h: &Header,
    cfg: &BuildConfig,
    e: &StoredEntry,
    previous: Option<usize>,
) -> Result<Problem, Bad> {
    let id = Id::of_stored(e);
    check_bookkeeping(h, &id, previous)?;
    let s = &e.solution;
    check_reports(h, &e.status, &s.ga, &s.scp)?;
    non_negative("solution.energy", s.energy)?;
    let problem = cfg.problem(e.index).map_err(|err| Bad {
        field: "solution".into(),
        reason: format!("its grid cell cannot be posed: {err}"),
    })?;
    let n = cfg.ocp.shooting.intervals(problem.t_f);
    let th = cfg.vehicle.thrusters.all();
    check_command_list(&s.commands, n, th).map_err(within("solution"))?;
    Ok(problem)
}
/// Check a decoded database (module docs); the error names `file`, the entry and the field.
pub fn check(db: &Database, file: &str) -> Result<(), DbError> {
    let at = |place: String, b: Bad| DbError::Inconsistent {
        file: file.to_string(),
        place,
        field: b.field,
        reason: b.reason,
    };
    check_header(&db.header).map_err(|b| at("header".into(), b))?;
    if let Some(path) = walk::find(db, |x| !x.is_finite()) {
        let (entry, field) = split_entry(&path);
        let reason = "is not a finite number".to_string();
        let place = entry.map_or_else(|| "header".into(), |k| place(db, k));
        return Err(at(place, Bad { field, reason }));
    }
    for (k, e) in db.entries.iter().enumerate() {
        let previous = k.checked_sub(1).map(|p| db.entries[p].index);
        check_entry(&db.header, e, previous).map_err(|b| at(place(db, k), b))?;
    }
    // The replays are independent and the costliest step: in parallel, the first failure in
    // entry order reported.
    let replayed = db
        .entries
        .par_iter()
        .enumerate()
        .map(|(k, e)| (k, check_replay(&db.header, e)))
        .find_first(|(_, r)| r.is_err());
    match replayed {
        Some((k, Err(b))) => Err(at(place(db, k), b)),
        _ => Ok(()),
    }
}

/// `entry K (d=..,psi=..,ui=..,uf=..)`, the key where the index names a case of the grid.
fn place(db: &Database, k: usize) -> String {
    let g = &db.header.grid;
    match db.entries.get(k).map(|e| e.index) {
        Some(i) if i < g.len() => format!("entry {k} ({})", g.key_text(&g.key_of(i))),
        _ => format!("entry {k}"),
    }
}

/// `entries[3].solution.t_f` -> (`Some(3)`, `solution.t_f`); a header path -> (`None`, the
/// path inside the header).
fn split_entry(path: &str) -> (Option<usize>, String) {
    let rest = path
        .strip_prefix("entries[")
        .and_then(|r| r.split_once(']'))
        .and_then(|(k, f)| Some((k.parse().ok()?, f)));
    match rest {
        Some((k, field)) => (Some(k), field.trim_start_matches('.').to_string()),
        None => (
            None,
            path.strip_prefix("header.").unwrap_or(path).to_string(),
        ),
    }
}

/// An input error of header table `table` (`""` for fields named from the root).
fn named(table: &'static str) -> impl Fn(crate::input::InputError) -> Bad {
    move |e| Bad {
        field: match e.field {
            Some(f) if !table.is_empty() => format!("{table}.{f}"),
            Some(f) => f,
            None => table.to_string(),
        },
        reason: e.reason,
    }
}

/// The header's settings are valid, each as its own file's reader requires.
fn check_header(h: &Header) -> Check {
    h.grid.validate().map_err(named("grid"))?;
    BuildConfig::from_header(h).validate().map_err(named(""))?;
    if let Some((k, n)) = h.shard {
        if n == 0 || k >= n {
            return bad(
                "shard",
                format!("{k}/{n} is not a valid shard (need K < N)"),
            );
        }
    }
    if let Some(f) = h.gains.invalid_field() {
        return bad(
            format!("gains.{f}"),
            "must be a finite, non-negative number",
        );
    }
    h.vehicle.validate().map_err(named("vehicle"))?;
    if vehicle_hash(&h.vehicle) != h.vehicle_hash {
        return bad(
            "vehicle_hash",
            "does not match the stored vehicle parameters",
        );
    }
    Ok(())
}

/// One entry (module docs, item 3) without its replay ([`check_replay`], run in parallel by
/// [`check`]); `previous` is the index of the entry before it.
fn check_entry(h: &Header, e: &Entry, previous: Option<usize>) -> Check {
    check_bookkeeping(h, &Id::of(e), previous)?;
    let s = &e.solution;
    check_boundaries(&h.grid, e.index, s).map_err(within("solution"))?;
    check_horizon(h, s).map_err(within("solution"))?;
    let th = h.vehicle.thrusters.all();
    check_command_list(&s.commands, s.intervals, th).map_err(within("solution"))?;
    check_times(s).map_err(within("solution"))?;
    check_outcome(h, e)
}

/// The same error with its field inside `table`.
fn within(table: &'static str) -> impl Fn(Bad) -> Bad {
    move |b| Bad {
        field: format!("{table}.{}", b.field),
        reason: b.reason,
    }
}

/// The bookkeeping fields of an entry, in memory or stored.
struct Id {
    index: usize,
    key: super::grid::CaseKey,
    attempts: u32,
    seed: u64,
}

impl Id {
    fn of(e: &Entry) -> Self {
        Self {
            index: e.index,
            key: e.key,
            attempts: e.attempts,
            seed: e.seed,
        }
    }

    fn of_stored(e: &StoredEntry) -> Self {
        Self {
            index: e.index,
            key: e.key,
            attempts: e.attempts,
            seed: e.seed,
        }
    }
}

/// Index, key, order, shard, attempts and seed.
fn check_bookkeeping(h: &Header, e: &Id, previous: Option<usize>) -> Check {
    let g = &h.grid;
    if e.index >= g.len() {
        return bad(
            "index",
            format!("{} is outside the {}-case grid", e.index, g.len()),
        );
    }
    if g.key_of(e.index) != e.key {
        return bad(
            "key",
            format!("{:?} is not the key of index {}", e.key, e.index),
        );
    }
    if previous.is_some_and(|p| p >= e.index) {
        return bad("index", "entries are not sorted by index and unique");
    }
    if let Some((k, n)) = h.shard {
        if e.index % n != k {
            return bad("index", format!("case {} is not in shard {k}/{n}", e.index));
        }
    }
    let attempts = h.retry.attempts;
    if e.attempts == 0 || e.attempts > attempts {
        return bad(
            "attempts",
            format!(
                "{} is outside 1..={attempts} (the retry policy)",
                e.attempts
            ),
        );
    }
    if !(0..e.attempts).any(|a| case_seed(h.seed, e.index, a) == e.seed) {
        return bad(
            "seed",
            format!(
                "{} is not the GA seed of any of its {} attempt(s)",
                e.seed, e.attempts
            ),
        );
    }
    Ok(())
}

/// The boundary conditions of grid cell `index` (module docs).
fn check_boundaries(g: &Grid, index: usize, s: &Solution) -> Check {
    if s.space != Space::YawPlane {
        return bad("space", "database entries are yaw-plane problems");
    }
    let c = g.case(index);
    let (start, target) = (c.start, c.target);
    let exact = [
        ("from.x", s.from.x, start.x),
        ("from.y", s.from.y, start.y),
        ("from.z", s.from.z, 0.0),
        ("from.psi", s.from.psi, start.psi),
        ("from.w", s.from.w, 0.0),
        ("to.x", s.to.x, target.x),
        ("to.y", s.to.y, target.y),
        ("to.z", s.to.z, 0.0),
        ("to.psi", s.to.psi, target.psi),
        ("to.w", s.to.w, 0.0),
    ];
    for (field, v, want) in exact {
        expect_close(field, v, want, "the grid cell's value")?;
    }
    for (field, v, cell) in [("from.u", s.from.u, start.u), ("to.u", s.to.u, target.u)] {
        if !(v >= 0.0 && v <= cell + CLOSE) {
            return bad(field, format!("{v} m/s is outside [0, {cell}] (the grid cell's speed, lowered only to what the vehicle reaches)"));
        }
    }
    Ok(())
}

/// `t_f` from the header's time rule, the interval count and length.
fn check_horizon(h: &Header, s: &Solution) -> Check {
    if s.plant != h.ocp.plant {
        return bad(
            "plant",
            format!(
                "{} is not the header's plant {}",
                s.plant.name(),
                h.ocp.plant.name()
            ),
        );
    }
    let t_f = horizon(&h.ocp, &s.from, &s.to, Space::YawPlane);
    expect_close("t_f", s.t_f, t_f, "the horizon of the header's time rule")?;
    let n = h.ocp.shooting.intervals(s.t_f);
    if s.intervals != n {
        return bad(
            "intervals",
            format!(
                "{} is not the {n} intervals of t_f = {} s",
                s.intervals, s.t_f
            ),
        );
    }
    expect_close("interval", s.interval, s.t_f / n as f64, "t_f / intervals")
}

/// One command per interval (`intervals` of them), each within the thrust limit.
fn check_command_list(commands: &[Thrusts], intervals: usize, th: &ThrusterSet) -> Check {
    if commands.len() != intervals {
        return bad(
            "commands",
            format!(
                "{} commands for the {intervals} intervals of the horizon",
                commands.len()
            ),
        );
    }
    for (k, c) in commands.iter().enumerate() {
        within_thrust(&format!("commands[{k}]"), c, th)?;
    }
    Ok(())
}

/// One thrust per thruster of the vehicle, each within its limits.
fn within_thrust(field: &str, t: &[f64], th: &ThrusterSet) -> Check {
    if t.len() != th.len() {
        let r = format!(
            "{} thrusts for the vehicle's {} thrusters",
            t.len(),
            th.len()
        );
        return bad(field.to_string(), r);
    }
    let beyond = |i: usize| {
        let (lo, hi) = th.limits(i);
        t[i] < lo * (1.0 + CLOSE) || t[i] > hi * (1.0 + CLOSE)
    };
    match (0..t.len()).find(|&i| beyond(i)) {
        Some(i) => {
            let (lo, hi) = th.limits(i);
            bad(
                format!("{field}[{i}]"),
                format!("{} N is beyond the thrust limits [{lo}, {hi}] N", t[i]),
            )
        }
        None => Ok(()),
    }
}

/// The stored trajectory runs from 0 to `t_f` at increasing times.
fn check_times(s: &Solution) -> Check {
    let tr = &s.trajectory;
    let (Some(first), Some(last)) = (tr.first(), tr.last()) else {
        return bad("trajectory", "is empty");
    };
    expect_close("trajectory[0].t", first.t, 0.0, "the start of the horizon")?;
    if let Some(k) = (1..tr.len()).find(|&k| tr[k].t <= tr[k - 1].t) {
        return bad(
            format!("trajectory[{k}].t"),
            format!(
                "{} s does not follow {} s: times must increase",
                tr[k].t,
                tr[k - 1].t
            ),
        );
    }
    let k = tr.len() - 1;
    expect_close(&format!("trajectory[{k}].t"), last.t, s.t_f, "t_f")
}

/// The entry's commands flown again on the header's plant from the start of its grid cell
/// ([`solution_of_stored`]): what they give (trajectory, terminal state and errors, outcome,
/// energy, boundary conditions, horizon) must be what is stored, every scalar to [`REPLAY`].
fn check_replay(h: &Header, e: &Entry) -> Check {
    let s = &e.solution;
    let problem = match BuildConfig::from_header(h).problem(e.index) {
        Ok(p) => p,
        Err(err) => return bad("solution", format!("its grid cell cannot be posed: {err}")),
    };
    let tr = problem.transcription();
    let flown = walk::scalars(&solution_of_stored(
        &problem,
        &tr,
        &s.commands,
        s.ga.clone(),
        s.scp.clone(),
    ));
    let (mut i, mut pair) = (0, None);
    let found = walk::find(s, |x| {
        let w = flown.get(i).copied();
        i += 1;
        let same = w.is_some_and(|w| (x - w).abs() <= REPLAY * (1.0 + x.abs().max(w.abs())));
        if !same {
            pair = Some((x, w));
        }
        !same
    });
    match (found, pair) {
        (Some(path), Some((x, Some(w)))) => bad(
            format!("solution.{path}"),
            format!(
                "{x} is not the {w} that the entry's commands give on the header's plant: \
                 this field or the commands were changed (a database built for another plant \
                 must be rebuilt)"
            ),
        ),
        (Some(path), _) => bad(
            format!("solution.{path}"),
            "has no counterpart in the replay",
        ),
        (None, _) if i != flown.len() => bad("solution", "is shorter than its replay"),
        (None, _) => Ok(()),
    }
}

/// The status follows the outcome; energies and costs are non-negative; the GA schedule is as
/// long as the header's `n` says.
fn check_outcome(h: &Header, e: &Entry) -> Check {
    let s = &e.solution;
    if e.status == EntryStatus::Good && s.outcome != Outcome::Reached {
        return bad("status", "is marked good but misses its target tolerance");
    }
    check_reports(h, &e.status, &s.ga, &s.scp)
}

/// A failure has a reason; the reports' energies and costs are non-negative; the GA schedule is
/// as long as the header's `n` says.
fn check_reports(h: &Header, status: &EntryStatus, ga: &GaReport, scp: &ScpReport) -> Check {
    if let EntryStatus::Failed { reason } = status {
        if reason.is_empty() {
            return bad("status", "is failed without a reason");
        }
    }
    for (field, v) in [
        ("solution.ga.energy", ga.energy),
        ("solution.ga.cost", ga.cost),
        ("solution.scp.energy", scp.energy),
        ("solution.scp.defect", scp.defect),
    ] {
        non_negative(field, v)?;
    }
    let genes = 2 * h.ocp.intervals;
    if ga.schedule.len() != genes {
        let n = ga.schedule.len();
        let reason = format!(
            "has {n} values; the header's n = {} gives {genes}",
            h.ocp.intervals
        );
        return bad("solution.ga.schedule", reason);
    }
    Ok(())
}

/// A stored entry flown again on the header's plant ([`solution_of_stored`], the function the
/// build stores): its full solution, refused if the energy is not the stored one within [`REPLAY`]
/// or if a good entry's commands miss the target.
fn replay_stored(problem: &Problem, e: &StoredEntry) -> Result<Entry, Bad> {
    let s = &e.solution;
    let tr = problem.transcription();
    let solution = solution_of_stored(problem, &tr, &s.commands, s.ga.clone(), s.scp.clone());
    let (x, w) = (s.energy, solution.energy);
    if (x - w).abs() > REPLAY * (1.0 + x.abs().max(w.abs())) {
        return Err(Bad {
            field: "solution.energy".into(),
            reason: format!(
                "{x} is not the {w} that the entry's commands give on the header's plant: \
                 the energy or the commands were changed (a database built for another plant \
                 must be rebuilt)"
            ),
        });
    }
    if e.status == EntryStatus::Good && solution.outcome != Outcome::Reached {
        return Err(Bad {
            field: "status".into(),
            reason: "is marked good but its commands miss the target tolerance".into(),
        });
    }
    Ok(Entry {
        index: e.index,
        key: e.key,
        status: e.status.clone(),
        attempts: e.attempts,
        seed: e.seed,
        solution,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_paths_split_into_the_entry_and_its_field() {
        assert_eq!(
            split_entry("entries[3].solution.trajectory[2].t"),
            (Some(3), "solution.trajectory[2].t".to_string())
        );
        assert_eq!(split_entry("header.ocp.dt"), (None, "ocp.dt".to_string()));
    }
}
