//! The interior-point stage: sequential convex programming by successive convexification
//! (SCvx: Mao, Szmuk and Acikmese, 2016-2018) on the multiple-shooting transcription
//! ([`super::transcription`]), each convex subproblem solved by clarabel's interior-point method.
//!
//! # One subproblem
//!
//! At the reference iterate `z_ref` (node states and commands), with the exact interval
//! Jacobians `J_k` (dual numbers):
//!
//! ```text
//! min  (h/2) sum_{k,i,g} c_i s_{k,i,g}  +  w_nu sum_k |nu_k|_1
//! s.t. X_0 = start state
//!      q_{k+1} = Phi_q(ref_k) + J_k (X_k - X_k,ref, c_k - c_k,ref) + nu_k     (virtual control)
//!      T_{k+1} = a_h T_k + (1 - a_h) c_k                                    (exact)
//!      (s_{k,i,g}, 1, a_g T_{k,i} + (1 - a_g) c_{k,i}) in PowerCone(1/p_i)  i.e. s >= |T(t_g)|^p_i
//!        (a thruster with another law in reverse: s >= (T(t_g) + r)^p_i forward and
//!        s' >= r^p'_i reverse, r >= 0, T(t_g) + r >= 0; see "Two laws" below)
//!      Eq 5.13 boxes at every node, terminal box at node n,
//!      c_k within the thrusters' limits and |c_k - c_k,ref| <= Delta       (trust region)
//!      |(x_k, y_k) - p_j| <= r_j at the pass nodes k_j, if any              (second-order cones)
//! ```
//!
//! The pass constraints ([`PassConstraint`], [`Scp::with_passes`]) are convex in the node
//! positions and kept exactly; a problem posed through several circles of acceptance (the
//! mission bound, [`super::mission_bound`]) uses them, a database entry has none.
//!
//! Obstacles ([`Scp::with_keep_out`]) are not convex to keep out of. Each subproblem keeps
//! every node's position in the half-plane clear of each obstacle by the clearance that touches
//! the clearance's offset of the obstacle where it is nearest to the node's reference position
//! ([`crate::world::Obstacle::keep_out_half_plane`]; docs/decisions.md, D162): linear rows
//! `n_k . (x_k, y_k) >= b_k`, taken afresh at each reference, as the dynamics are. For a circle
//! or a convex polygon the half-plane lies inside the clear region, so every solution of a
//! subproblem keeps its nodes clear, and the side each node passes an obstacle on is the side
//! of its reference: the start chooses it.
//!
//! The virtual control `nu` (split as `nu+ - nu-`, both `>= 0`) makes every subproblem feasible
//! whatever the reference: the terminal box can always be met through it. Its l1 penalty
//! `w_nu` is an exact penalty: large enough, the optimum has `nu = 0`.
//!
//! # Two laws: forward and reverse (docs/decisions.md, D90)
//!
//! A thruster whose reverse law `c' |T|^p'` differs from its forward one `c |T|^p` (bench data:
//! the T200 draws more in reverse) has, at each quadrature point, a reverse part `r >= 0` with
//! `T(t_g) + r >= 0` and two cones, `s >= (T(t_g) + r)^p` at cost `c` and `s' >= r^p'` at cost
//! `c'`. Both costs grow with `r`, so the optimum has `r = max(0, -T(t_g))`: the forward law
//! for a forward thrust, the reverse law for a reverse one, exactly, and the subproblem stays
//! conic. A thruster with one law in both directions keeps its one cone (the DST-R-100-4's
//! subproblems are unchanged).
//!
//! # Acceptance (the ratio test)
//!
//! The true penalized cost is `J(z) = E(z) + w_nu sum_k |q_{k+1} - Phi_q(X_k, c_k)|_1` with the
//! nonlinear map; the subproblem's optimal value `L` is its prediction. With
//! `rho = (J(z_ref) - J(z*)) / (J(z_ref) - L)`, the step is accepted if `rho >= rho_accept`; the
//! trust region shrinks by `shrink` if `rho < rho_low` and grows by `grow` (up to `T_max`) if
//! `rho > rho_high`. The first subproblem's solution is always accepted: the seed (the GA's
//! closed loop, sampled) does not satisfy the linear constraints, so there is nothing to
//! compare it with.
//!
//! # Termination ([`ScpStatus`])
//!
//! Converged when the predicted decrease is below `tolerance * max(1, J(z_ref))` and the defects
//! are below `defect_tolerance`; `Infeasible` when the prediction has converged but defects
//! remain and the subproblem still needed virtual control (the penalty could not remove it);
//! while the subproblem meets its linearized dynamics without virtual control the iterations go
//! on, each step removing the defects left by the last; `TrustRegionCollapsed` when
//! `Delta < min_radius`; `IterationLimit`; `SubproblemFailed` with clarabel's status.
//!
//! # Setup once, update after
//!
//! The subproblems share one sparsity pattern (every Jacobian entry is stored, zero or not), so
//! clarabel is set up once ([`DefaultSolver::new`], with presolve and zero-dropping off, which
//! data updates require) and later subproblems only refill `A` and `b`
//! ([`DefaultSolver::update_A`], [`DefaultSolver::update_b`]): the equilibration and the
//! symbolic factorization of the KKT matrix are reused. clarabel solves each subproblem for
//! the step `d = z - z_ref` from the reference (rows `A d + s = b - A z_ref`), the same problem
//! started at the reference: 6.5 % fewer interior-point iterations (docs/decisions.md, D147). clarabel's interior-point steps are
//! longer than its defaults ([`QP_MAX_STEP_FRACTION`], [`QP_BACKTRACK`]; docs/decisions.md,
//! D140); its supernodal LDL and its other settings stay as they are (D141).

use super::plant::{idx, NQ};
use super::sensitivity::MAX_VARS;
use super::sparse::{Pattern, Triplets};
use super::stage::{with_defaults, History, StageSummary, Stop};
use super::transcription::{Iterate, Linearization, StateBox, Transcription};
use super::{bad_setting, OptError};
use crate::vehicle::thrusters::{Thrusts, MAX_THRUSTERS};
use crate::world::Obstacle;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use serde::{Deserialize, Serialize};

/// clarabel's tightest gap and feasibility tolerance (absolute and relative), for the
/// subproblems near convergence: 1e-6 (clarabel's default is 1e-8; docs/decisions.md, D44;
/// measured in docs/optimal-control.md). The SCP's own tolerance ([`ScpSettings::tolerance`])
/// is far coarser.
pub const QP_TOLERANCE: f64 = 1e-6;

/// clarabel's loosest tolerance, for the first subproblem and those far from convergence
/// (docs/decisions.md, D100).
pub const QP_TOLERANCE_LOOSE: f64 = 1e-4;

/// clarabel's largest step, as a fraction of the step to the cones' boundary: 0.999 (clarabel's
/// default is 0.99). With [`QP_BACKTRACK`], 12.6 % fewer interior-point iterations over the
/// thesis grid with the entries' energies within 0.03 % (docs/decisions.md, D140).
pub const QP_MAX_STEP_FRACTION: f64 = 0.999;

/// The factor by which clarabel shortens a step that leaves the power cones' interior: 0.9
/// (clarabel's default is 0.8): finer backtracking keeps longer steps (docs/decisions.md, D140).
pub const QP_BACKTRACK: f64 = 0.9;

/// The clarabel tolerance of a subproblem is this factor times the predicted relative decrease
/// of the one before, within `[QP_TOLERANCE, QP_TOLERANCE_LOOSE]` ([`qp_tolerance`]).
pub const QP_TOLERANCE_FACTOR: f64 = 1e-2;

/// The clarabel tolerance of a subproblem after one whose predicted decrease was `decrease`
/// (relative to `max(1, J)`; infinite before the first): a subproblem is solved about a
/// hundred times more accurately than the SCP is still from its optimum, and no more
/// (inexact SCP; docs/decisions.md, D100): at the default convergence threshold
/// ([`ScpSettings::tolerance`], a relative decrease of 1e-3) it is 1e-5.
pub fn qp_tolerance(decrease: f64) -> f64 {
    if decrease.is_nan() {
        return QP_TOLERANCE;
    }
    (QP_TOLERANCE_FACTOR * decrease).clamp(QP_TOLERANCE, QP_TOLERANCE_LOOSE)
}

with_defaults! {
    /// Settings of the SCP stage (serializable; stored in the database header). Why the
    /// defaults are what they are, measured on the grid: docs/optimal-control.md, "The
    /// optimizers' settings".
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct ScpSettings {
        /// Most subproblems, >= 1.
        pub max_iterations: usize = 40,
        /// Initial trust-region radius, > 0, dimensionless: the region is `|dc| <= radius T_max`
        /// on every command and `radius` times 1 rad, 1 m/s, 1 rad/s (heading, surge, yaw rate)
        /// and 0.5 m/s (sway, heave) on the node states before the last.
        pub initial_radius: f64 = 0.2,
        /// Trust region below which the run stops, > 0.
        pub min_radius: f64 = 1e-6,
        /// Initial penalty weight on the virtual control of every state (J per unit of
        /// defect), positive. The weights then adapt (module docs): the l1 penalty is exact
        /// when each weight exceeds the largest multiplier of its dynamics rows.
        pub virtual_weight: f64 = 100.0,
        /// Smallest ratio for acceptance, in [0, rho_low).
        pub rho_accept: f64 = 0.0,
        /// Below this ratio the region shrinks, in (rho_accept, rho_high).
        pub rho_low: f64 = 0.25,
        /// Above this ratio the region grows, in (rho_low, 1].
        pub rho_high: f64 = 0.7,
        /// Shrink factor, in (0, 1).
        pub shrink: f64 = 0.5,
        /// Growth factor, >= 1.
        pub grow: f64 = 2.0,
        /// Relative predicted decrease below which the run has converged, > 0. Near the
        /// optimum the iterations converge linearly (the Lagrangian Hessian is projected onto
        /// the positive semidefinite cone), so the energy left is about the last predicted
        /// decrease.
        pub tolerance: f64 = 1e-3,
        /// Largest l1 dynamics defect of a converged solution (summed over states and
        /// intervals), positive, in units of the states (a millimetre, 0.06 deg); the stored
        /// solution is the commands re-simulated without defects, checked against the
        /// tolerance.
        pub defect_tolerance: f64 = 1e-3,
        /// clarabel's iteration limit per subproblem, >= 1.
        pub qp_max_iterations: u32 = 60,
    }
}

impl ScpSettings {
    /// Checks every field's range; the error names the first offending field.
    pub fn validate(&self) -> Result<(), OptError> {
        let pos = |f: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad_setting(f, format!("must be finite and > 0, got {v}")))
            }
        };
        if self.max_iterations == 0 {
            return Err(bad_setting("max_iterations", "must be at least 1"));
        }
        pos("initial_radius", self.initial_radius)?;
        pos("min_radius", self.min_radius)?;
        pos("virtual_weight", self.virtual_weight)?;
        pos("tolerance", self.tolerance)?;
        pos("defect_tolerance", self.defect_tolerance)?;
        let ordered = 0.0 <= self.rho_accept
            && self.rho_accept < self.rho_low
            && self.rho_low < self.rho_high
            && self.rho_high <= 1.0;
        if !ordered {
            return Err(bad_setting(
                "rho_low",
                "need 0 <= rho_accept < rho_low < rho_high <= 1",
            ));
        }
        if !(self.shrink > 0.0 && self.shrink < 1.0) {
            return Err(bad_setting("shrink", "must be in (0, 1)"));
        }
        if !(self.grow.is_finite() && self.grow >= 1.0) {
            return Err(bad_setting("grow", "must be finite and >= 1"));
        }
        if self.qp_max_iterations == 0 {
            return Err(bad_setting("qp_max_iterations", "must be at least 1"));
        }
        Ok(())
    }
}

/// How the SCP stage ended: the stages' one vocabulary ([`Stop`]); an SCP run ends
/// [`Stop::Converged`], [`Stop::Infeasible`], [`Stop::TrustRegionCollapsed`],
/// [`Stop::IterationLimit`] or [`Stop::SubproblemFailed`].
pub type ScpStatus = Stop;

/// What the SCP stage reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScpReport {
    /// How it ended.
    pub status: ScpStatus,
    /// Subproblems solved.
    pub iterations: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// clarabel iterations over all subproblems.
    pub qp_iterations: u32,
    /// Energy of the result (J), by the transcription's quadrature.
    pub energy: f64,
    /// l1 dynamics defect of the result.
    pub defect: f64,
    /// `J` after each accepted step.
    pub history: History,
}

impl StageSummary for ScpReport {
    fn stop(&self) -> &Stop {
        &self.status
    }
    fn iterations(&self) -> usize {
        self.iterations
    }
    fn history(&self) -> &[f64] {
        &self.history
    }
}

impl ScpReport {
    /// The report of a run before its first step.
    fn empty() -> Self {
        Self {
            status: ScpStatus::IterationLimit,
            iterations: 0,
            accepted: 0,
            qp_iterations: 0,
            energy: 0.0,
            defect: 0.0,
            history: vec![],
        }
    }
}

/// Offsets of each variable group in clarabel's vector.
#[derive(Debug, Clone, Copy)]
struct Layout {
    n: usize,
    nqa: usize,
    nt: usize,
    c0: usize,
    s0: usize,
    v0: usize,
    /// The reverse parts `(s', r)` of the thrusters with two laws (module docs), after the
    /// virtual control.
    r0: usize,
    /// Number of thrusters with two laws, and `split[i]` the position of thruster `i` among
    /// them (`usize::MAX` for a thruster with one law).
    na: usize,
    split: [usize; MAX_THRUSTERS],
    vars: usize,
}

impl Layout {
    fn new(tr: &Transcription) -> Self {
        let (n, nqa, nt) = (tr.n, tr.nqa(), tr.nt());
        let c0 = (n + 1) * (nqa + nt);
        let s0 = c0 + n * nt;
        let v0 = s0 + 2 * n * nt;
        let r0 = v0 + 2 * n * nqa;
        let mut split = [usize::MAX; MAX_THRUSTERS];
        let mut na = 0;
        for (i, j) in split.iter_mut().enumerate().take(nt) {
            if !tr.model.thrusters.power_map(i).is_symmetric() {
                (*j, na) = (na, na + 1);
            }
        }
        Self {
            n,
            nqa,
            nt,
            c0,
            s0,
            v0,
            r0,
            na,
            split,
            vars: r0 + 4 * n * na,
        }
    }
    /// The reverse energy `s'` (`part` 0) or the reverse part `r` (`part` 1) of thruster `i`
    /// (which has two laws) at node `k`, quadrature point `g`.
    fn rev(&self, k: usize, i: usize, g: usize, part: usize) -> usize {
        self.r0 + 4 * (k * self.na + self.split[i]) + 2 * g + part
    }
    /// The l1 norm of the virtual control `nu+, nu-` in the solution `x`: the variables from
    /// `v0` up to the reverse parts of the thrusters with two laws, which are thrust, not
    /// defect.
    fn virtual_control(&self, x: &[f64]) -> f64 {
        x[self.v0..self.r0].iter().map(|v| v.abs()).sum()
    }
    /// Whether thruster `i` has two laws.
    fn two_laws(&self, i: usize) -> bool {
        self.split[i] != usize::MAX
    }
    /// Column of active state `a` (or thrust `nqa + i`) at node `k`.
    fn x(&self, k: usize, j: usize) -> usize {
        k * (self.nqa + self.nt) + j
    }
    fn c(&self, k: usize, i: usize) -> usize {
        self.c0 + k * self.nt + i
    }
    fn s(&self, k: usize, i: usize, g: usize) -> usize {
        self.s0 + 2 * (k * self.nt + i) + g
    }
    fn nu(&self, k: usize, a: usize, sign: usize) -> usize {
        self.v0 + 2 * (k * self.nqa + a) + sign
    }
}

/// Rows of `A z + slack = b` with `slack` in the cones, in assembly order.
struct Rows<'a> {
    t: &'a mut Triplets,
    b: &'a mut Vec<f64>,
}

impl Rows<'_> {
    fn next(&self) -> usize {
        self.b.len()
    }
    /// `sum coef * z = rhs` or `<= rhs` (the cone decides).
    fn row(&mut self, entries: &[(usize, f64)], rhs: f64) {
        let r = self.next();
        for &(c, v) in entries {
            self.t.push(r, c, v);
        }
        self.b.push(rhs);
    }
    /// `lo <= z[col] <= hi` as two nonnegative rows.
    fn boxed(&mut self, col: usize, lo: f64, hi: f64) {
        self.row(&[(col, 1.0)], hi);
        self.row(&[(col, -1.0)], -lo);
    }
}

/// The SCP solver: its state, one step at a time ([`Scp::step`]), and its termination.
pub struct Scp<'a> {
    tr: &'a Transcription,
    settings: ScpSettings,
    layout: Layout,
    cones: Vec<SupportedConeT<f64>>,
    q: Vec<f64>,
    pattern: Option<Pattern>,
    solver: Option<DefaultSolver<f64>>,
    triplets: Triplets,
    b: Vec<f64>,
    /// The current reference (the last accepted iterate).
    pub reference: Iterate,
    j_ref: f64,
    radius: f64,
    seeded: bool,
    /// Penalty weight of each active state's virtual control.
    weights: Vec<f64>,
    /// The dual variables of the last solved subproblem.
    duals: Vec<f64>,
    /// The Lagrangian Hessian blocks of the intervals at the reference (PSD).
    hessians: Vec<[[f64; MAX_VARS]; MAX_VARS]>,
    p_pattern: Option<Pattern>,
    p_triplets: Triplets,
    /// Consecutive subproblems clarabel failed on.
    failures: u32,
    /// The l1 norm of the virtual control in the last subproblem's solution.
    virtual_control: f64,
    /// The last subproblem's predicted decrease relative to `max(1, J(z_ref))` (infinite before
    /// the first): sets the next subproblem's clarabel tolerance ([`qp_tolerance`]).
    last_decrease: f64,
    /// The clarabel tolerance the solver is set to.
    qp_tol: f64,
    /// clarabel's step settings `[max_step_fraction, linesearch_backtrack_step]`
    /// ([`QP_MAX_STEP_FRACTION`], [`QP_BACKTRACK`]).
    qp_steps: [f64; 2],
    /// Whether clarabel solves for the step from the reference (D147) rather than for the
    /// variables themselves (the form before it, kept for the test that compares the two).
    step_form: bool,
    report: ScpReport,
    /// Second-order cone constraints on node positions (module docs).
    passes: Vec<PassConstraint>,
    /// Obstacles every node keeps out of, and by how much (module docs).
    keep_out: KeepOut,
}

/// Obstacles that the node positions keep clear of (module docs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KeepOut {
    /// The obstacles (circles or polygons; the half-planes are exact for convex shapes).
    pub obstacles: Vec<Obstacle>,
    /// How far every node stays from each (m), >= 0.
    pub clearance: f64,
}

/// Obstacles farther than this from every node of the seed (m) are left out of the
/// subproblems: a trajectory does not move that far while it converges.
pub const KEEP_OUT_REACH: f64 = 50.0;

/// A node's horizontal position inside a circle: `|(x_k, y_k) - center| <= radius`, a
/// second-order cone (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassConstraint {
    /// The node `k` (1 to `n`).
    pub node: usize,
    /// The circle's centre `[north, east]` (m).
    pub center: [f64; 2],
    /// Its radius (m), > 0.
    pub radius: f64,
}

impl<'a> Scp<'a> {
    /// A solver for `tr` seeded at `seed` (which needs `tr.n` commands and `tr.n + 1` nodes).
    pub fn new(
        tr: &'a Transcription,
        seed: Iterate,
        settings: &ScpSettings,
    ) -> Result<Self, OptError> {
        settings.validate()?;
        if seed.c.len() != tr.n || seed.q.len() != tr.n + 1 || seed.t.len() != tr.n + 1 {
            return Err(OptError::InvalidProblem(format!(
                "seed has {} commands and {} nodes, the transcription {} intervals",
                seed.c.len(),
                seed.q.len(),
                tr.n
            )));
        }
        let layout = Layout::new(tr);
        let weights = vec![settings.virtual_weight; layout.nqa];
        let q = objective(tr, &layout, &weights);
        let defect = tr.defect_by_state(&seed);
        let j_ref = tr.energy(&seed) + weights.iter().zip(defect).map(|(w, d)| w * d).sum::<f64>();
        Ok(Self {
            tr,
            cones: Vec::new(),
            q,
            pattern: None,
            solver: None,
            triplets: Triplets::default(),
            b: Vec::new(),
            reference: seed,
            j_ref,
            radius: settings.initial_radius,
            seeded: true,
            weights,
            duals: Vec::new(),
            hessians: vec![[[0.0; MAX_VARS]; MAX_VARS]; tr.n],
            p_pattern: None,
            p_triplets: Triplets::default(),
            failures: 0,
            passes: Vec::new(),
            keep_out: KeepOut::default(),
            virtual_control: 0.0,
            last_decrease: f64::INFINITY,
            qp_tol: QP_TOLERANCE_LOOSE,
            qp_steps: [QP_MAX_STEP_FRACTION, QP_BACKTRACK],
            step_form: true,
            report: ScpReport::empty(),
            settings: settings.clone(),
            layout,
        })
    }

    /// The same solver with the position of node `k` of each pass constrained to its circle
    /// (module docs); before the first [`Scp::step`].
    pub fn with_passes(mut self, passes: &[PassConstraint]) -> Result<Self, OptError> {
        self.passes = self.with_checked_passes(passes)?;
        Ok(self)
    }

    /// The same solver with every node kept clear of the obstacles of `keep_out` that come
    /// within [`KEEP_OUT_REACH`] of the seed (module docs); before the first [`Scp::step`].
    pub fn with_keep_out(mut self, keep_out: &KeepOut) -> Result<Self, OptError> {
        let ok = keep_out.clearance.is_finite() && keep_out.clearance >= 0.0;
        if !ok {
            return Err(OptError::InvalidProblem(format!(
                "keep-out clearance {} m must be finite and >= 0",
                keep_out.clearance
            )));
        }
        let z = &self.reference;
        let near = |o: &Obstacle| {
            z.q.iter()
                .any(|q| o.signed_distance([q[idx::X], q[idx::Y]]) < KEEP_OUT_REACH)
        };
        self.keep_out = KeepOut {
            obstacles: keep_out
                .obstacles
                .iter()
                .filter(|o| near(o))
                .cloned()
                .collect(),
            clearance: keep_out.clearance,
        };
        Ok(self)
    }

    /// The same solver with its first step judged by the ratio test like any other, for a
    /// seed that already meets the subproblems' constraints but the dynamics (a solution on a
    /// coarser mesh, a flown trajectory): without this the first step is always accepted.
    pub fn judging_the_seed(mut self) -> Self {
        self.seeded = false;
        self
    }

    /// The penalty weights of the virtual control, one per active state (J per unit of
    /// defect), as adapted so far (module docs).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The same solver with these penalty weights to start from (one per active state, each
    /// positive; others are ignored), e.g. those another solve of a nearby problem adapted.
    pub fn with_weights(mut self, weights: &[f64]) -> Self {
        if weights.len() == self.weights.len() && weights.iter().all(|w| w.is_finite() && *w > 0.0)
        {
            self.weights = weights.to_vec();
            self.q = objective(self.tr, &self.layout, &self.weights);
            self.j_ref = self.merit(&self.reference);
        }
        self
    }

    /// `passes`, each checked against the transcription.
    fn with_checked_passes(
        &self,
        passes: &[PassConstraint],
    ) -> Result<Vec<PassConstraint>, OptError> {
        for p in passes {
            let ok = (1..=self.tr.n).contains(&p.node)
                && p.radius.is_finite()
                && p.radius > 0.0
                && p.center.iter().all(|c| c.is_finite());
            if !ok {
                return Err(OptError::InvalidProblem(format!(
                    "pass constraint {p:?} on a transcription of {} intervals",
                    self.tr.n
                )));
            }
        }
        Ok(passes.to_vec())
    }

    /// The true penalized cost `J` of an iterate.
    fn merit(&self, z: &Iterate) -> f64 {
        let d = self.tr.defect_by_state(z);
        self.tr.energy(z) + self.weights.iter().zip(d).map(|(w, d)| w * d).sum::<f64>()
    }

    /// Raise the penalty weight of every state whose dynamics multipliers reached it (the
    /// subproblem preferred virtual control there), to twice its largest multiplier; then the
    /// objective and the reference's merit follow.
    fn update_weights(&mut self) -> Result<(), String> {
        let l = self.layout;
        let per = l.nqa + l.nt;
        let mut lambda = vec![0.0f64; l.nqa];
        for k in 0..l.n {
            for (a, m) in lambda.iter_mut().enumerate() {
                *m = m.max(self.duals[per + k * per + a].abs());
            }
        }
        let mut changed = false;
        for (w, m) in self.weights.iter_mut().zip(&lambda) {
            if *m >= 0.9 * *w {
                *w = (2.0 * m).max(2.0 * *w);
                changed = true;
            }
        }
        if changed {
            self.q = objective(self.tr, &l, &self.weights);
            self.j_ref = self.merit(&self.reference);
        }
        Ok(())
    }

    /// Assemble `A`, `b` (and, the first time, the cones) at the reference.
    fn assemble(&mut self, lin: &[Linearization]) {
        let (tr, l) = (self.tr, self.layout);
        self.triplets.clear();
        self.b.clear();
        let mut rows = Rows {
            t: &mut self.triplets,
            b: &mut self.b,
        };
        let z = &self.reference;
        let act = tr.space().active_states();
        // Zero cone: start state, dynamics.
        for (a, &s) in act.iter().enumerate() {
            rows.row(&[(l.x(0, a), 1.0)], tr.q0[s]);
        }
        for i in 0..l.nt {
            rows.row(&[(l.x(0, l.nqa + i), 1.0)], tr.t0[i]);
        }
        for (k, lk) in lin.iter().enumerate() {
            dynamics_rows(&mut rows, &l, tr, z, k, lk);
        }
        let n_zero = rows.next();
        // Nonnegative cone: Eq 5.13 boxes, terminal box, commands with the trust region, nu >= 0.
        for k in 1..=l.n {
            let boxes = if k == l.n {
                &tr.terminal_boxes
            } else {
                &tr.path_boxes
            };
            let region = (k < l.n).then_some(self.radius);
            state_boxes(&mut rows, &l, act, (k, &z.q[k]), boxes, region);
        }
        for k in 0..l.n {
            for i in 0..l.nt {
                let th = &tr.model.thrusters;
                let r = self.radius * th.max_thrust();
                let (t_lo, t_hi) = th.limits(i);
                let (lo, hi) = intersect(t_lo, t_hi, z.c[k][i], r);
                rows.boxed(l.c(k, i), lo, hi);
            }
            for a in 0..l.nqa {
                for sign in 0..2 {
                    rows.row(&[(l.nu(k, a, sign), -1.0)], 0.0);
                }
            }
        }
        let lg: Vec<[f64; 2]> = (0..l.nt).map(|i| tr.lag_gauss(i)).collect();
        reverse_part_rows(&mut rows, &l, &lg);
        keep_out_rows(&mut rows, &l, act, z, &self.keep_out);
        let n_nonneg = rows.next() - n_zero;
        power_cone_rows(&mut rows, &l, &lg);
        pass_rows(&mut rows, &l, act, &self.passes);
        if self.cones.is_empty() {
            self.cones = cones(tr, &l, [n_zero, n_nonneg], self.passes.len());
        }
    }

    /// clarabel's settings: presolve and zero-dropping off (data updates need them off), the
    /// gap and feasibility tolerances at `tol` ([`qp_tolerance`]), no iterative refinement of
    /// the KKT solves: it took a fifth of a case's time on the grid, and without it the
    /// subproblems need the same number of interior-point iterations and the stored energies
    /// do not change (docs/optimal-control.md); and longer interior-point steps
    /// ([`QP_MAX_STEP_FRACTION`], [`QP_BACKTRACK`]; docs/decisions.md, D140).
    fn clarabel_settings(&self, tol: f64) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(self.settings.qp_max_iterations)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .iterative_refinement_enable(false)
            .max_step_fraction(self.qp_steps[0])
            .linesearch_backtrack_step(self.qp_steps[1])
            .build()
            .expect("valid clarabel settings")
    }

    /// Set clarabel up (first subproblem) or refill its data; then solve.
    fn solve_subproblem(&mut self) -> Result<Vec<f64>, String> {
        let rows = self.b.len();
        let zr = self.reference_vector();
        let q = if self.step_form {
            self.q.clone()
        } else {
            self.absolute_objective()
        };
        let b = self.step_rhs(&zr);
        self.assemble_hessian();
        match (&self.pattern, &self.p_pattern, &mut self.solver) {
            (Some(p), Some(pp), Some(s)) => {
                s.update_P(&pp.values(&self.p_triplets))
                    .map_err(|e| e.to_string())?;
                s.update_q(&q).map_err(|e| e.to_string())?;
                s.update_A(&p.values(&self.triplets))
                    .map_err(|e| e.to_string())?;
                s.update_b(&b).map_err(|e| e.to_string())?;
            }
            _ => {
                let vars = self.layout.vars;
                let p = Pattern::new(rows, vars, &self.triplets);
                let pp = Pattern::new(vars, vars, &self.p_triplets);
                let s = DefaultSolver::new(
                    &pp.matrix,
                    &q,
                    &p.matrix,
                    &b,
                    &self.cones,
                    self.clarabel_settings(self.qp_tol),
                )
                .map_err(|e| format!("{e:?}"))?;
                self.pattern = Some(p);
                self.p_pattern = Some(pp);
                self.solver = Some(s);
            }
        }
        let tol = qp_tolerance(self.last_decrease);
        if tol != self.qp_tol {
            let settings = self.clarabel_settings(tol);
            let s = self.solver.as_mut().expect("set up above");
            s.update_settings(settings).map_err(|e| format!("{e:?}"))?;
            self.qp_tol = tol;
        }
        let s = self.solver.as_mut().expect("set up above");
        s.solve();
        self.report.qp_iterations += s.solution.iterations;
        match s.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                self.duals.clone_from(&s.solution.z);
                Ok(zr.iter().zip(&s.solution.x).map(|(r, d)| r + d).collect())
            }
            other => Err(format!("{other:?}")),
        }
    }

    /// The reference as a point of clarabel's vector: its node states and commands, every other
    /// variable (energies, virtual control, reverse parts) at zero. The subproblems are posed in
    /// the step from it (D147; all zero without the step form, which poses them in `z`).
    fn reference_vector(&self) -> Vec<f64> {
        let (l, z) = (self.layout, &self.reference);
        let act = self.tr.space().active_states();
        let mut zr = vec![0.0; l.vars];
        if !self.step_form {
            return zr;
        }
        for k in 0..=l.n {
            for (a, &s) in act.iter().enumerate() {
                zr[l.x(k, a)] = z.q[k][s];
            }
            for i in 0..l.nt {
                zr[l.x(k, l.nqa + i)] = z.t[k][i];
            }
        }
        for k in 0..l.n {
            for i in 0..l.nt {
                zr[l.c(k, i)] = z.c[k][i];
            }
        }
        zr
    }

    /// The linear objective of the subproblem in `z` itself (without the step form, D147):
    /// `q - P z_ref` (the quadratic model is in the step `z - z_ref`).
    fn absolute_objective(&self) -> Vec<f64> {
        let nd = self.layout.nqa + 2 * self.layout.nt;
        let mut q = self.q.clone();
        for k in 0..self.layout.n {
            let (cols, zr, h) = (self.block(k), self.block_ref(k), &self.hessians[k]);
            for u in 0..nd {
                q[cols[u]] -= (0..nd).map(|v| h[u][v] * zr[v]).sum::<f64>();
            }
        }
        q
    }

    /// The right-hand side of the rows in the step `d = z - zr`: `b - A zr`.
    fn step_rhs(&self, zr: &[f64]) -> Vec<f64> {
        let mut b = self.b.clone();
        for (&(r, c), v) in self.triplets.at.iter().zip(&self.triplets.values) {
            b[r] -= v * zr[c];
        }
        b
    }

    /// The columns of interval `k`'s block `[q_active, T, c]` (the Jacobian's order).
    fn block(&self, k: usize) -> [usize; MAX_VARS] {
        let l = self.layout;
        std::array::from_fn(|j| {
            if j < l.nqa + l.nt {
                l.x(k, j)
            } else if j < l.nqa + 2 * l.nt {
                l.c(k, j - l.nqa - l.nt)
            } else {
                usize::MAX
            }
        })
    }

    /// The reference's values in interval `k`'s block.
    fn block_ref(&self, k: usize) -> [f64; MAX_VARS] {
        let (l, z) = (self.layout, &self.reference);
        let act = self.tr.space().active_states();
        std::array::from_fn(|j| {
            if j < l.nqa {
                z.q[k][act[j]]
            } else if j < l.nqa + l.nt {
                z.t[k][j - l.nqa]
            } else if j < l.nqa + 2 * l.nt {
                z.c[k][j - l.nqa - l.nt]
            } else {
                0.0
            }
        })
    }

    /// The upper triangle of `P = blockdiag(H_k)`: every entry, zero or not, but the rows and
    /// columns of the positions, which are structurally zero (the rate does not depend on
    /// them, [`super::sensitivity`]).
    fn assemble_hessian(&mut self) {
        let nd = self.layout.nqa + 2 * self.layout.nt;
        let act = self.tr.space().active_states();
        let curved: Vec<usize> = (0..nd)
            .filter(|&j| j >= act.len() || !is_position(act[j]))
            .collect();
        self.p_triplets.clear();
        for k in 0..self.layout.n {
            let cols = self.block(k);
            let h = &self.hessians[k];
            for &u in &curved {
                for &v in &curved {
                    if cols[u] <= cols[v] {
                        self.p_triplets.push(cols[u], cols[v], h[u][v]);
                    }
                }
            }
        }
    }

    /// The model's value at the subproblem solution `x`: `q x + 0.5 (x - z_ref)' P (x - z_ref)`.
    fn model_value(&self, x: &[f64]) -> f64 {
        let nd = self.layout.nqa + 2 * self.layout.nt;
        let mut m: f64 = self.q.iter().zip(x).map(|(a, b)| a * b).sum();
        for k in 0..self.layout.n {
            let (cols, zr, h) = (self.block(k), self.block_ref(k), &self.hessians[k]);
            let d: Vec<f64> = (0..nd).map(|u| x[cols[u]] - zr[u]).collect();
            for u in 0..nd {
                for v in 0..nd {
                    m += 0.5 * d[u] * h[u][v] * d[v];
                }
            }
        }
        m
    }

    /// The exact linearization of every interval at the reference and, once a subproblem has
    /// given multipliers, the Lagrangian Hessian blocks there (clarabel's `P x + q + A' z = 0`:
    /// the dynamics rows carry `-Phi`, so `lam = -z`).
    fn linearize(&mut self) -> Vec<Linearization> {
        let (l, z) = (self.layout, &self.reference);
        let per = l.nqa + l.nt;
        if self.duals.is_empty() {
            return (0..l.n)
                .map(|k| self.tr.linearize(&z.q[k], &z.t[k], &z.c[k]))
                .collect();
        }
        let mut lin = Vec::with_capacity(l.n);
        for k in 0..l.n {
            let lam: Vec<f64> = (0..l.nqa).map(|a| -self.duals[per + k * per + a]).collect();
            let lk = self.tr.linearize_with_hessian(
                (&z.q[k], &z.t[k], &z.c[k]),
                &lam,
                &mut self.hessians[k],
            );
            lin.push(lk);
        }
        lin
    }

    /// The iterate in clarabel's solution vector.
    fn extract(&self, x: &[f64]) -> Iterate {
        let (tr, l) = (self.tr, self.layout);
        let act = tr.space().active_states();
        let node = |k: usize| {
            let mut q = tr.q0;
            for (a, &s) in act.iter().enumerate() {
                q[s] = x[l.x(k, a)];
            }
            let t = Thrusts::from_fn(l.nt, |i| x[l.x(k, l.nqa + i)]);
            (q, t)
        };
        let (q, t): (Vec<[f64; NQ]>, Vec<Thrusts>) = (0..=l.n).map(node).unzip();
        let c = (0..l.n)
            .map(|k| Thrusts::from_fn(l.nt, |i| x[l.c(k, i)]))
            .collect();
        Iterate { q, t, c }
    }

    /// One SCvx iteration: linearize, solve, ratio test. `Some(status)` when the run is over.
    pub fn step(&mut self) -> Option<ScpStatus> {
        if self.report.iterations >= self.settings.max_iterations {
            return Some(ScpStatus::IterationLimit);
        }
        let lin = self.linearize();
        self.assemble(&lin);
        self.report.iterations += 1;
        let x = match self.solve_subproblem() {
            Ok(x) => {
                self.failures = 0;
                x
            }
            Err(clarabel_status) => return self.subproblem_failed(clarabel_status),
        };
        let predicted = self.j_ref - self.model_value(&x);
        self.last_decrease = predicted.abs() / self.j_ref.max(1.0);
        self.virtual_control = self.layout.virtual_control(&x);
        let mut trial = self.extract(&x);
        let mut j_new = self.merit(&trial);
        let accepted = self.j_ref - j_new >= self.settings.rho_accept * predicted;
        if !self.seeded && !accepted {
            match self.second_order_correction(&lin, &x) {
                Ok(Some((t, j))) if j < j_new => (trial, j_new) = (t, j),
                Ok(_) => {}
                Err(clarabel_status) => return self.subproblem_failed(clarabel_status),
            }
        }
        if !j_new.is_finite() {
            // The nonlinear map diverged at the trial point: a rejected step.
            self.radius *= self.settings.shrink;
            return (self.radius < self.settings.min_radius)
                .then_some(ScpStatus::TrustRegionCollapsed);
        }
        self.conclude(trial, j_new, predicted)
    }

    /// A subproblem clarabel could not solve (a numerical failure, not infeasibility: the
    /// virtual control makes every subproblem feasible) counts as a rejected step; three in a row
    /// end the run.
    fn subproblem_failed(&mut self, clarabel_status: String) -> Option<ScpStatus> {
        self.failures += 1;
        self.radius *= self.settings.shrink;
        if self.failures >= 3 {
            return Some(ScpStatus::SubproblemFailed { clarabel_status });
        }
        (self.radius < self.settings.min_radius).then_some(ScpStatus::TrustRegionCollapsed)
    }

    /// Accept or reject the trial (ratio test), then the weights; `Some` when the run is over.
    fn conclude(&mut self, trial: Iterate, j_new: f64, predicted: f64) -> Option<ScpStatus> {
        let actual = self.j_ref - j_new;
        let weights = self.weights.clone();
        let end = if self.seeded {
            self.seeded = false;
            self.accept(trial, j_new);
            None
        } else if predicted <= self.settings.tolerance * self.j_ref.max(1.0) {
            if actual >= 0.0 {
                self.accept(trial, j_new);
            }
            self.converged_or_not(actual)
        } else {
            self.update_radius(actual / predicted, trial, j_new)
        };
        if let Err(clarabel_status) = self.update_weights() {
            return Some(ScpStatus::SubproblemFailed { clarabel_status });
        }
        match end {
            // Raised weights change the problem: not converged yet.
            Some(ScpStatus::Converged | ScpStatus::Infeasible { .. })
                if weights != self.weights =>
            {
                None
            }
            other => other,
        }
    }

    /// The end once the prediction has converged: `Converged` if the defects are below their
    /// tolerance, `Infeasible` if the subproblem, solved at [`QP_TOLERANCE`], still needed
    /// virtual control, else `None` (go on, the next subproblem at [`QP_TOLERANCE`]; a step that
    /// raised the merit shrinks the region, as a rejected one).
    fn converged_or_not(&mut self, actual: f64) -> Option<ScpStatus> {
        let tol = self.settings.defect_tolerance;
        let defect = self.tr.defects(&self.reference);
        if defect <= tol {
            Some(ScpStatus::Converged)
        } else if self.virtual_control > tol && self.qp_tol <= QP_TOLERANCE {
            Some(ScpStatus::Infeasible { defect })
        } else {
            if self.virtual_control > tol {
                // A subproblem solved at a looser tolerance leaves virtual control of the order
                // of that tolerance: solve the next one tight before calling the run
                // infeasible (D100).
                self.last_decrease = 0.0;
            }
            if actual < 0.0 {
                self.radius *= self.settings.shrink;
            }
            (self.radius < self.settings.min_radius).then_some(ScpStatus::TrustRegionCollapsed)
        }
    }

    /// The second-order correction (Nocedal and Wright, Sec 15.6) against the Maratos effect:
    /// the same subproblem with each dynamics row's right-hand side moved by the remainder
    /// `Phi(X*, c*) - (Phi_ref + J (z* - z_ref))` of the trial `x`, so the corrected step meets
    /// the dynamics to second order. Returns the corrected trial and its merit.
    fn second_order_correction(
        &mut self,
        lin: &[Linearization],
        x: &[f64],
    ) -> Result<Option<(Iterate, f64)>, String> {
        let l = self.layout;
        let (per, nd) = (l.nqa + l.nt, l.nqa + 2 * l.nt);
        let trial = self.extract(x);
        let act = self.tr.space().active_states();
        for (k, lk) in lin.iter().enumerate() {
            let (cols, zr) = (self.block(k), self.block_ref(k));
            let phi = self.tr.phi(&trial.q[k], &trial.t[k], &trial.c[k]);
            for (a, &s) in act.iter().enumerate() {
                let lin_val: f64 = lk.phi[s]
                    + (0..nd)
                        .map(|j| lk.jac[a][j] * (x[cols[j]] - zr[j]))
                        .sum::<f64>();
                self.b[per + k * per + a] += phi[s] - lin_val;
            }
        }
        let zr = self.reference_vector();
        let b = self.step_rhs(&zr);
        let s = self.solver.as_mut().expect("a subproblem was solved");
        s.update_b(&b).map_err(|e| e.to_string())?;
        s.solve();
        self.report.qp_iterations += s.solution.iterations;
        if !matches!(
            s.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Ok(None);
        }
        let xs: Vec<f64> = zr.iter().zip(&s.solution.x).map(|(r, d)| r + d).collect();
        let corrected = self.extract(&xs);
        let j = self.merit(&corrected);
        Ok(Some((corrected, j)))
    }

    /// The ratio test's outcome: accept or reject, resize the region.
    fn update_radius(&mut self, rho: f64, trial: Iterate, j_new: f64) -> Option<ScpStatus> {
        let s = &self.settings;
        if rho >= s.rho_accept {
            let grow = rho > s.rho_high;
            let shrink = rho < s.rho_low;
            self.accept(trial, j_new);
            if grow {
                self.radius = (self.radius * self.settings.grow).min(1.0);
            } else if shrink {
                self.radius *= self.settings.shrink;
            }
        } else {
            self.radius *= s.shrink;
        }
        (self.radius < self.settings.min_radius).then_some(ScpStatus::TrustRegionCollapsed)
    }

    fn accept(&mut self, z: Iterate, j: f64) {
        self.reference = z;
        self.j_ref = j;
        self.report.accepted += 1;
        self.report.history.push(j);
    }

    /// Step until the run ends; the last accepted iterate and the report.
    pub fn run(self) -> (Iterate, ScpReport) {
        let (z, report, _) = self.run_with_pass_multipliers();
        (z, report)
    }

    /// [`Scp::run`], with the last subproblem's multiplier `(z_0, z_x, z_y)` of each pass
    /// constraint's cone: moving pass `j`'s circle by `dw` changes the optimal energy by
    /// `z_x dw_x + z_y dw_y` to first order (`z_0 = |(z_x, z_y)|` where the constraint holds).
    pub fn run_with_pass_multipliers(mut self) -> (Iterate, ScpReport, Vec<[f64; 3]>) {
        let (report, multipliers) = self.run_on();
        (self.reference, report, multipliers)
    }

    /// [`Scp::run_with_pass_multipliers`] without giving the solver up: the report of this run
    /// and the pass multipliers; the result is [`Scp::reference`]. [`Scp::restart`] then
    /// starts another run from it.
    pub fn run_on(&mut self) -> (ScpReport, Vec<[f64; 3]>) {
        let status = loop {
            if let Some(s) = self.step() {
                break s;
            }
        };
        self.end_run(status)
    }

    /// The report of the run so far ([`ScpReport::history`] grows with each accepted step).
    pub fn report(&self) -> &ScpReport {
        &self.report
    }

    /// End the run with `status` (a caller that steps on its own and stops by a rule of its
    /// own): the report and the pass multipliers, as [`Scp::run_on`].
    pub fn end_run(&mut self, status: ScpStatus) -> (ScpReport, Vec<[f64; 3]>) {
        self.report.status = status;
        self.report.energy = self.tr.energy(&self.reference);
        self.report.defect = self.tr.defects(&self.reference);
        let np = self.passes.len();
        let tail = self.duals.len().saturating_sub(3 * np);
        let multipliers = self.duals[tail..]
            .chunks_exact(3)
            .map(|z| [z[0], z[1], z[2]])
            .collect();
        (self.report.clone(), multipliers)
    }

    /// A new run from `reference` with other pass constraints (as many; the reference should
    /// meet them, its first step is judged by the ratio test), keeping the penalty weights and
    /// the trust region (at least its initial radius): the mission bound moves its pass nodes
    /// this way instead of starting over. clarabel is set up again where the passes moved (the
    /// pattern did); the report starts afresh.
    pub fn restart(
        &mut self,
        reference: Iterate,
        passes: &[PassConstraint],
    ) -> Result<(), OptError> {
        let tr = self.tr;
        if reference.c.len() != tr.n
            || reference.q.len() != tr.n + 1
            || passes.len() != self.passes.len()
        {
            return Err(OptError::InvalidProblem(format!(
                "restart with {} commands and {} pass constraints, the solver has {} and {}",
                reference.c.len(),
                passes.len(),
                tr.n,
                self.passes.len()
            )));
        }
        if passes != self.passes.as_slice() {
            self.passes = self.with_checked_passes(passes)?;
            (self.pattern, self.p_pattern, self.solver) = (None, None, None);
        }
        self.j_ref = self.merit(&reference);
        self.reference = reference;
        self.radius = self.radius.max(self.settings.initial_radius);
        self.failures = 0;
        self.report = ScpReport::empty();
        Ok(())
    }
}

/// The linear objective: `xi r_i h / 2` on each energy variable (`xi r_i` the power
/// coefficient `c_i` of thruster `i`, `r_i` its effort's), the state's weight on each virtual
/// control.
fn objective(tr: &Transcription, l: &Layout, weights: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; l.vars];
    for k in 0..l.n {
        for i in 0..l.nt {
            let m = tr.model.thrusters.effort_map(i);
            for g in 0..2 {
                q[l.s(k, i, g)] = tr.xi() * m.forward.coefficient * 0.5 * tr.h;
                if l.two_laws(i) {
                    q[l.rev(k, i, g, 0)] = tr.xi() * m.reverse.coefficient * 0.5 * tr.h;
                }
            }
        }
        for (a, w) in weights.iter().enumerate() {
            for sign in 0..2 {
                q[l.nu(k, a, sign)] = *w;
            }
        }
    }
    q
}

/// The linearized dynamics of interval `k` (mechanical, with virtual control) and the exact
/// thrust lag.
fn dynamics_rows(
    rows: &mut Rows,
    l: &Layout,
    tr: &Transcription,
    z: &Iterate,
    k: usize,
    lk: &Linearization,
) {
    let act = tr.space().active_states();
    let nd = l.nqa + 2 * l.nt;
    let mut zref = [0.0; MAX_VARS];
    for (a, &s) in act.iter().enumerate() {
        zref[a] = z.q[k][s];
    }
    for i in 0..l.nt {
        zref[l.nqa + i] = z.t[k][i];
        zref[l.nqa + l.nt + i] = z.c[k][i];
    }
    let mut e: Vec<(usize, f64)> = Vec::with_capacity(nd + 3);
    for (a, &s) in act.iter().enumerate() {
        e.clear();
        e.push((l.x(k + 1, a), 1.0));
        let jr = &lk.jac[a];
        for (j, v) in jr.iter().enumerate().take(l.nqa + l.nt) {
            e.push((l.x(k, j), -v));
        }
        for i in 0..l.nt {
            e.push((l.c(k, i), -jr[l.nqa + l.nt + i]));
        }
        e.push((l.nu(k, a, 0), -1.0));
        e.push((l.nu(k, a, 1), 1.0));
        let lin_ref: f64 = (0..nd).map(|j| jr[j] * zref[j]).sum();
        rows.row(&e, lk.phi[s] - lin_ref);
    }
    for i in 0..l.nt {
        let (ti, ah) = (l.nqa + i, tr.lag_h(i));
        rows.row(
            &[
                (l.x(k + 1, ti), 1.0),
                (l.x(k, ti), -ah),
                (l.c(k, i), -(1.0 - ah)),
            ],
            0.0,
        );
    }
}

/// The power cones' rows, in the order of [`cones`]: `(s, 1, T(t_g) [+ r])`, i.e.
/// `s >= |T(t_g)|^p` (1.5 for the thesis' law), then `(s', 1, r)`, `s' >= r^p'`, for each
/// thruster with two laws (module docs, "Two laws"; `lg` the lag weights at the Gauss points).
fn power_cone_rows(rows: &mut Rows, l: &Layout, lg: &[[f64; 2]]) {
    for k in 0..l.n {
        for (i, lg) in lg.iter().enumerate() {
            for (g, a) in lg.iter().enumerate() {
                rows.row(&[(l.s(k, i, g), -1.0)], 0.0);
                rows.row(&[], 1.0);
                let mut e = vec![(l.x(k, l.nqa + i), -a), (l.c(k, i), -(1.0 - a))];
                if l.two_laws(i) {
                    e.push((l.rev(k, i, g, 1), -1.0));
                }
                rows.row(&e, 0.0);
            }
        }
    }
    for k in 0..l.n {
        for i in (0..l.nt).filter(|&i| l.two_laws(i)) {
            for g in 0..2 {
                rows.row(&[(l.rev(k, i, g, 0), -1.0)], 0.0);
                rows.row(&[], 1.0);
                rows.row(&[(l.rev(k, i, g, 1), -1.0)], 0.0);
            }
        }
    }
}

/// The cones of the subproblem's rows: `[zero, nonnegative]` rows, the power cones of
/// [`power_cone_rows`] and one second-order cone per pass constraint.
fn cones(
    tr: &Transcription,
    l: &Layout,
    linear: [usize; 2],
    passes: usize,
) -> Vec<SupportedConeT<f64>> {
    let th = &tr.model.thrusters;
    let mut out = vec![
        SupportedConeT::ZeroConeT(linear[0]),
        SupportedConeT::NonnegativeConeT(linear[1]),
    ];
    for _ in 0..l.n {
        for i in 0..l.nt {
            let alpha = 1.0 / th.effort_map(i).forward.exponent;
            out.extend((0..2).map(|_| SupportedConeT::PowerConeT(alpha)));
        }
    }
    for _ in 0..l.n {
        for i in (0..l.nt).filter(|&i| l.two_laws(i)) {
            let alpha = 1.0 / th.effort_map(i).reverse.exponent;
            out.extend((0..2).map(|_| SupportedConeT::PowerConeT(alpha)));
        }
    }
    out.extend((0..passes).map(|_| SupportedConeT::SecondOrderConeT(3)));
    out
}

/// The nonnegative rows of the reverse parts (module docs, "Two laws"): `r >= 0` and
/// `T(t_g) + r >= 0` for each thruster with two laws (`lg` its lag weights at the Gauss points).
fn reverse_part_rows(rows: &mut Rows, l: &Layout, lg: &[[f64; 2]]) {
    for k in 0..l.n {
        for i in (0..l.nt).filter(|&i| l.two_laws(i)) {
            for (g, a) in lg[i].iter().enumerate() {
                let r = l.rev(k, i, g, 1);
                rows.row(&[(r, -1.0)], 0.0);
                rows.row(
                    &[(l.x(k, l.nqa + i), -a), (l.c(k, i), -(1.0 - a)), (r, -1.0)],
                    0.0,
                );
            }
        }
    }
}

/// The second-order cones `(r, x_k - p_x, y_k - p_y)` of the pass constraints (module docs).
fn pass_rows(rows: &mut Rows, l: &Layout, act: &[usize], passes: &[PassConstraint]) {
    let col = |k: usize, state: usize| state_col(l, act, k, state);
    for p in passes {
        rows.row(&[], p.radius);
        rows.row(&[(col(p.node, idx::X), -1.0)], -p.center[0]);
        rows.row(&[(col(p.node, idx::Y), -1.0)], -p.center[1]);
    }
}

/// The column of state `state` (active) at node `k`.
fn state_col(l: &Layout, act: &[usize], k: usize, state: usize) -> usize {
    let a = act.iter().position(|&s| s == state);
    l.x(k, a.expect("x and y are active in every space"))
}

/// The keep-out rows `n_k . (x_k, y_k) >= b_k` of every node `k >= 1` and obstacle, each
/// half-plane taken at the reference's node position (module docs).
fn keep_out_rows(rows: &mut Rows, l: &Layout, act: &[usize], z: &Iterate, keep: &KeepOut) {
    for o in &keep.obstacles {
        for k in 1..=l.n {
            let p = [z.q[k][idx::X], z.q[k][idx::Y]];
            let (n, b) = o.keep_out_half_plane(p, keep.clearance);
            let (cx, cy) = (state_col(l, act, k, idx::X), state_col(l, act, k, idx::Y));
            rows.row(&[(cx, -n[0]), (cy, -n[1])], -b);
        }
    }
}

/// Whether mechanical state `state` is a position (north, east, down).
fn is_position(state: usize) -> bool {
    matches!(state, idx::X | idx::Y | idx::Z)
}

/// The scale of the trust region on each mechanical state (rad, m/s, rad/s per unit radius);
/// positions have none (they enter the dynamics only through the velocities and the heading).
fn region_scale(state: usize) -> Option<f64> {
    match state {
        idx::PSI | idx::U | idx::R => Some(1.0),
        idx::V | idx::W => Some(0.5),
        _ => None,
    }
}

/// `[lo, hi]` intersected with `[c - r, c + r]`; where they do not meet, the point of `[lo, hi]`
/// nearest to `c`.
fn intersect(lo: f64, hi: f64, c: f64, r: f64) -> (f64, f64) {
    let (a, b) = ((c - r).max(lo), (c + r).min(hi));
    if a <= b {
        (a, b)
    } else {
        let p = c.clamp(lo, hi);
        (p, p)
    }
}

/// The boxes of node `k` (state `q_ref` in the reference), intersected with the trust region of
/// half-width `region` (times [`region_scale`]) when given.
fn state_boxes(
    rows: &mut Rows,
    l: &Layout,
    act: &[usize],
    (k, q_ref): (usize, &[f64; NQ]),
    boxes: &[StateBox],
    region: Option<f64>,
) {
    for (a, &s) in act.iter().enumerate() {
        let b = boxes.iter().find(|b| b.state == s);
        let (mut lo, mut hi) = b.map_or((f64::NEG_INFINITY, f64::INFINITY), |b| (b.lo, b.hi));
        if let (Some(r), Some(scale)) = (region, region_scale(s)) {
            (lo, hi) = intersect(lo, hi, q_ref[s], r * scale);
        }
        if lo.is_finite() && hi.is_finite() {
            rows.boxed(l.x(k, a), lo, hi);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subproblems_are_solved_as_accurately_as_the_progress_needs() {
        // Before the first subproblem and far from convergence: the loose tolerance.
        assert_eq!(qp_tolerance(f64::INFINITY), QP_TOLERANCE_LOOSE);
        assert_eq!(qp_tolerance(0.3), QP_TOLERANCE_LOOSE);
        // At the default convergence threshold, a hundred times finer than it.
        let at_threshold = qp_tolerance(ScpSettings::default().tolerance);
        assert!((at_threshold - 1e-5).abs() < 1e-18, "{at_threshold}");
        // Never finer than the tight tolerance, also for a zero or negative prediction.
        assert_eq!(qp_tolerance(1e-7), QP_TOLERANCE);
        assert_eq!(qp_tolerance(0.0), QP_TOLERANCE);
        assert_eq!(qp_tolerance(f64::NAN), QP_TOLERANCE);
    }

    /// The virtual control is `nu` alone: a solution whose only nonzero variables are the
    /// reverse parts `(s', r)` of the BlueROV2 Heavy's two-law thrusters has none, and one
    /// with every `nu` at 1e-3 has `2 n nqa 1e-3` of it, whatever its reverse parts.
    #[test]
    fn the_virtual_control_leaves_out_the_reverse_parts() {
        use super::super::plant::{PlantKind, ReducedModel, Space};
        use crate::vehicle::presets::Preset;
        let p = Preset::Bluerov2Heavy.params();
        let model = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, &p, [0.0; 3]);
        let nt = model.thrusters.len();
        let tr = Transcription {
            model,
            n: 5,
            h: 1.0,
            substeps: 2,
            q0: [0.0; NQ],
            t0: Thrusts::from_fn(nt, |_| 0.0),
            path_boxes: vec![],
            terminal_boxes: vec![],
        };
        let l = Layout::new(&tr);
        assert!(l.na > 0 && l.vars > l.r0, "the T200 has two laws");
        let mut x = vec![0.0; l.vars];
        x[l.r0..].iter_mut().for_each(|v| *v = 2.0);
        assert_eq!(l.virtual_control(&x), 0.0);
        x[l.v0..l.r0].iter_mut().for_each(|v| *v = 1e-3);
        let want = 2.0 * (l.n * l.nqa) as f64 * 1e-3;
        assert!((l.virtual_control(&x) - want).abs() < 1e-12);
    }

    /// D140: on a thesis-grid case (20 m at 45 deg, from rest to 0.65 m/s, from the straight
    /// line) the longer interior-point steps take about a quarter fewer clarabel iterations than
    /// clarabel's default steps (measured 78 against 102 before D147, in 7 subproblems each), to
    /// the same energy within 0.01 %.
    #[test]
    fn longer_interior_point_steps_take_fewer_iterations_to_the_same_energy() {
        use crate::control::AutopilotGains;
        use crate::ocp::problem::{Endpoint, OcpSettings, Problem, Space};
        use crate::vehicle::VehicleParams;
        let psi = 45f64.to_radians();
        let to = Endpoint {
            x: 20.0 * psi.cos(),
            y: 20.0 * psi.sin(),
            u: 0.65,
            psi,
            ..Endpoint::default()
        };
        let (params, gains) = (VehicleParams::dst_r100_4(), AutopilotGains::default());
        let p = Problem::new(
            Endpoint::default(),
            to,
            Space::YawPlane,
            OcpSettings::default(),
            &params,
            gains,
        )
        .unwrap();
        let tr = p.transcription();
        let run = |steps: [f64; 2]| {
            let mut scp =
                Scp::new(&tr, p.straight_line_seed(&tr), &ScpSettings::default()).unwrap();
            scp.qp_steps = steps;
            scp.run().1
        };
        let longer = run([QP_MAX_STEP_FRACTION, QP_BACKTRACK]);
        let clarabel = run([0.99, 0.8]);
        assert!(longer.status.is_converged() && clarabel.status.is_converged());
        assert!(
            (longer.qp_iterations as f64) < 0.85 * clarabel.qp_iterations as f64,
            "{} against {} interior-point iterations",
            longer.qp_iterations,
            clarabel.qp_iterations
        );
        assert_same_energy(&longer, &clarabel, 1e-4, "longer steps");
    }

    /// Whether two runs end at the same energy within `rel` (relative to `b`'s).
    fn assert_same_energy(a: &ScpReport, b: &ScpReport, rel: f64, what: &str) {
        let change = (a.energy - b.energy).abs() / b.energy;
        assert!(
            change < rel,
            "{what}: {} J against {} J",
            a.energy,
            b.energy
        );
    }

    /// D147: on every fifteenth case of the thesis grid (9 cases, from the straight line),
    /// solving each subproblem for the step from the reference takes fewer interior-point
    /// iterations than solving it for the variables themselves (measured 954 against 1073), to
    /// the same energies.
    #[test]
    fn subproblems_solved_for_the_step_take_fewer_iterations_to_the_same_energy() {
        let cfg = crate::db::build::BuildConfig::thesis();
        let (mut step, mut absolute) = (0, 0);
        for index in (0..cfg.grid.len()).step_by(15) {
            let p = cfg.problem(index).unwrap();
            let tr = p.transcription();
            let run = |step_form: bool| {
                let mut scp = Scp::new(&tr, p.straight_line_seed(&tr), &cfg.scp).unwrap();
                scp.step_form = step_form;
                scp.run().1
            };
            let (s, a) = (run(true), run(false));
            assert!(
                s.status.is_converged() && a.status.is_converged(),
                "case {index}"
            );
            assert_same_energy(&s, &a, 5e-4, &format!("case {index}"));
            (step, absolute) = (step + s.qp_iterations, absolute + a.qp_iterations);
        }
        assert!(
            (step as f64) < 0.95 * absolute as f64,
            "{step} against {absolute} interior-point iterations"
        );
    }

    #[test]
    fn position_states_are_the_ones_left_out_of_the_hessian() {
        use super::super::plant::{idx, Space};
        let curved: Vec<usize> = Space::ThreeD
            .active_states()
            .iter()
            .copied()
            .filter(|&s| !is_position(s))
            .collect();
        let mut rate_inputs = Space::ThreeD.rate_inputs().to_vec();
        rate_inputs.sort();
        assert_eq!(curved, rate_inputs);
        assert!(is_position(idx::Z));
    }
}
