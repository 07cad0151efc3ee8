#!/usr/bin/env python3
"""The thesis grid's 135 energy-optimal control problems solved by CasADi + FATROP (or IPOPT)
with JIT-compiled functions: an independent solve of the family `rov-oc build-db --grid thesis`
solves, to time the two side by side on one machine.

A benchmark tool, outside the test run (nothing in `cargo test` calls it). It needs Python 3
with `casadi` (3.8.x wheels include the FATROP plugin) and `numpy`, and gcc for the JIT:

    python3 -m venv /tmp/casadi-venv && /tmp/casadi-venv/bin/pip install casadi numpy
    /tmp/casadi-venv/bin/python tools/casadi_fatrop_family.py --cases all --json > family.json
    /tmp/casadi-venv/bin/python tools/casadi_fatrop_family.py --cases 0,49,107 --solver ipopt
    /tmp/casadi-venv/bin/python tools/casadi_fatrop_family.py --cases 130 --no-jit

Options: `--cases all|i,j,k` (flat indices of the thesis grid, distance outermost, final speed
innermost, as `rov-oc db show --case I`); `--solver fatrop|ipopt`; `--jit interval|nlp|none`
(below; `--no-jit` is `--jit none`); `--jit-flags` (gcc's, default `-O1`); `--tol` (the
solver's tolerance, default 1e-6; 0 for the solver's own 1e-8); `--json` (one JSON document on
stdout, the progress on stderr); `--rov-oc BINARY` and `--db FILE` (the entries compared with:
by default `$ROV_OC`, else this repository's `target/release/rov-oc`, else `rov-oc` on the
PATH, and `database/thesis.rovdb`; `--rov-oc none` skips the comparison); `--guess entry`
(start from the entry's commands, to check that the entry is a local optimum of this NLP; not
for timing); `--check-plant` (only replay the entries' commands through the interval map,
below); `--eps`, `--expand`, `--verbose`. The exit code is 0 when every case converged.

# What it solves

The interior-point stage's NLP of each case (`src/ocp/transcription.rs`, `src/ocp/seed.rs`),
on the plant the thesis database is solved on (`BuildConfig::thesis`: the reduced nonlinear
model of the DST-R-100-4 in the yaw plane, no current):

- the case (`src/db/grid.rs`): start at the origin, heading 0, speed `u_i`; target at
  `(d cos psi_db, d sin psi_db)`, heading `psi_db`, speed `u_f`; boundary speeds clipped to
  what the plant reaches (`reachable_boundaries`), `t_f` by the time rule rounded to 0.05 s
  (`final_time`, `horizon`), `n = max(ceil(t_f / 2 s), 40)` intervals of `h = t_f / n`,
  `M = ceil(h / 0.1 s)` RK4 substeps per interval. All of it is recomputed here from the
  grid and checked against the entry's `problem` block (boundary speeds, target, `t_f`, `n`,
  `h`, heading box) when the entries are read; the run stops on a difference;
- states at the nodes `k = 0..n`: `x, y, psi, u, v, r` and the actual thrusts `T1..T3` (the
  horizontal thrusters); controls: the commands `c_k`, held over interval `k`;
- dynamics: `q_{k+1} = Phi(q_k, T_k, c_k)`, `M` RK4 substeps of the level 6-DOF kinetics (rows
  `u, v, w, r` of `M^-1 (tau - C_RB(nu) nu - C_A(nu) nu - D(nu) nu - g)` with the Munk entries
  of `C_A` cancelled, as `src/ocp/level.rs` reads them off the 6-DOF model; the coefficients are
  found here the same way, by polarization of the same force functions, and checked against a
  direct 6-DOF evaluation) with the thrusts at each RK4 stage from the lag's exact solution
  `T(t) = l T_k + (1 - l) c_k`, `l = exp(-t / 0.1 s)`; `T_{k+1} = a_h T_k + (1 - a_h) c_k`,
  `a_h = exp(-h / 0.1 s)`. The entries' stored commands, simulated through this interval map,
  end at the entries' terminal states and energies (all 135: within 3e-16 of the state, 2e-15
  relative of the energy; `--check-plant`);
- objective: `E = xi (h/2) sum_k sum_i sum_g e(T_i(t_g))` over the two Gauss-Legendre points
  `t_g` of each interval, `xi = 0.568 W/N^1.5`, `e(T) = |T|^1.5`;
- bounds: `X_0` the start state (start thrusts the surge trim of `u_i`); at nodes `1..n-1`
  `0 <= u <= 1.3 m/s` and the heading box (90 deg beyond the start heading, the bearing and
  `psi_f`); every command within +-22 N; at node `n` the terminal box (+-0.03 m on x and y,
  +-0.2 deg, +-0.01 m/s, +-0.5 deg/s on r) intersected with the path box. A case whose entry
  needed the retry (`attempts > 1`: `d=3,psi=45,ui=1.3,uf=1.3`, the one case of the 135) uses
  the retry's wider box (`Tolerance::relaxed_box`: 0.3 m, 0.8 deg, 0.04 m/s), as its entry was
  solved with it (`rov-oc db show --json` prints the header's box, not the retry's).

# Where it differs from rov-oc

- `|T|^1.5` is smoothed to `(T^2 + eps^2)^0.75 - eps^1.5`, `eps = 1e-3 N` (`--eps`), so that
  the NLP solvers' second derivatives exist at `T = 0` (rov-oc keeps `|T|^1.5` exactly, as
  power cones); the energy reported is evaluated with the exact `|T|^1.5` on the solution.
- The method: one interior-point NLP solve (FATROP's, with its Riccati-structured linear
  algebra, or IPOPT's) with exact Hessians from a cold start, against rov-oc's sequential
  convex programming. Both converge to local optima of the same NLP, not always the same one:
  rov-oc stops at a relative decrease of 1e-3 (`ScpSettings::tolerance`). No GA: the initial
  guess is a straight line (positions, heading and surge interpolated from start to target,
  sway and yaw rate zero, thrusts and commands at the surge trim of the node's speed).
- The tolerance: 1e-6 by default. At FATROP's own 1e-8 it stalls on `d=3,psi=1,ui=0.65,uf=0.65`
  (363 iterations, dual infeasibility about 1e-6, inertia correction at every iteration; the
  energy already within 0.004 % of the entry's) and returns unconverged; at 1e-6 every case
  tried converges, with the same energies and one or two iterations fewer at most.
- The structure: `n` and `M` follow from `t_f`, so the 135 cases have 25 distinct `(n, M)`
  pairs and 20 distinct `M` (1 to 20). One parametric NLP is built per pair (the boundary
  conditions and boxes enter as the bounds `lbx/ubx/lbg/ubg`, `h = t_f / n` as the parameter,
  so a case whose pair was seen reuses its solver) over one SX interval map per `M`, called
  once per interval in the MX NLP. FATROP's stage structure is detected (`structure_detection:
  auto` with the constraints' `equality` flags; `N = n + 1` stages).

# The JIT (`--jit`)

- `interval` (the default): the SX interval map is compiled, and with it every derivative
  function CasADi makes of it (its Jacobian; the forward-over-adjoint of the Lagrangian's
  Hessian, 10 directions); the MX NLP around them runs in CasADi's virtual machine. Compiled
  once per `M`, shared by every `n`.
- `nlp`: the NLP's whole oracle functions (`nlp_f`, `nlp_g`, their derivatives, `nlp_hess_l`)
  are generated and compiled, the interval map inlined as calls: no virtual machine, once per
  `(n, M)`. Measured on `d=3,psi=45,ui=1.3,uf=1.3` (`M = 2`): 0.096 s of solver time against
  0.145 s for `interval`; on `d=40,psi=90,ui=1.3,uf=1.3` (`M = 10`, tolerance 1e-8) 0.291 s
  against 0.312 s; it compiles 25 structures instead of 20 and longer each.
- `none`: no compilation (solves 4 to 10 times slower).

The generated derivative code grows with `M` (the Hessian's function is about 12 000 SX
instructions per substep), and gcc's time grows faster: for `M = 10` one compile took 27 s at
`-O1`, 179 s at `-O2`, 254 s at `-O3 -fno-tree-vectorize`, and the whole `M = 10` structure
52 s at `-O1` against 282 s at `-O3`, whose solve was about 12 % faster (0.276 s against
0.312 s of processor time, one run each at a load of 3-4). `-O1` is the default so that the
family compiles in well under an hour (about 40 min estimated for the 20 interval maps, from
10 min for 7 of them at a load of 4 on 2 cores); `--jit-flags=-O3` trades about five times the
compile time for those 12 %. `--expand` expands the whole NLP to SX instead (the code then
grows with `n M`: 3.4 MB of C for `n = 40, M = 1`, 56 MB for `M = 10`), impractical to
compile here.

# What it reports

The compile time (wall, summed over the interval maps and NLP solvers built; with `--jit
none` only the construction), the solver time summed over the cases (`t_wall_total` and
`t_proc_total` of `solver.stats()`, with `record_time`), the process CPU time of the solve
loop (`time.process_time()`, the Python-side setup of each call included), the iterations, the
cases converged, and per case the energy against the rov-oc entry's (`rov-oc db show --json`,
`solution.energy_j`) as a relative difference, the terminal box's largest violation and the
largest dynamics defect.
"""

import argparse
import atexit
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    import casadi as ca
except ImportError:  # pragma: no cover
    sys.exit("casadi is needed: python3 -m venv /tmp/casadi-venv && "
             "/tmp/casadi-venv/bin/pip install casadi numpy")

# ---------------------------------------------------------------------------------------------
# The vehicle: VehicleParams::dst_r100_4 (src/vehicle/params.rs), ThrusterLayout::dst_r100_4.
# ---------------------------------------------------------------------------------------------

U_MAX = 1.3
R_MAX = math.radians(20.0)
GAUSS = (0.2113248654051871, 0.7886751345948129)


def dst_r100_4():
    """The parameters of the DST-R-100-4 (neutral trim), as `VehicleParams::dst_r100_4`."""
    mass, gravity, rho = 15.5, 9.81, 1000.0
    inertia = np.array([[0.292, 0.0, 0.04], [0.0, 0.724, 0.0], [0.04, 0.0, 0.817]])
    r_b = np.array([0.0, 0.0, -0.015])
    added = np.array([-43.2267, -15.8276, -43.2267, -0.5627, -0.2473, -0.5627])
    t_max, d, h = 22.0, 0.095, 0.067
    weight = mass * gravity
    bg = -r_b[2]
    n_r_lti = -(2.0 * t_max * d) / R_MAX
    quad = -24.7 * U_MAX ** 2
    share = quad / (quad + -1.576 * U_MAX)
    n_r, n_rr = (1.0 - share) * n_r_lti, share * n_r_lti / R_MAX

    def rot_damping(zeta, inertia_total, restoring):
        omega_n = math.sqrt(restoring / inertia_total)
        return -2.0 * zeta * omega_n * inertia_total

    k_p = rot_damping(0.3, inertia[0, 0] - added[3], weight * bg)
    m_q = rot_damping(0.8, inertia[1, 1] - added[4], weight * bg)
    k_q0, k_t0, diameter = 0.045, 0.35, 0.076
    xi = 2.0 * math.pi * k_q0 / (math.sqrt(rho) * diameter * k_t0 ** 1.5)

    def column(position, direction):
        e = np.array(direction, float) / np.linalg.norm(direction)
        r = np.array(position, float)
        return np.concatenate([e, np.cross(r, e)]) + 0.0

    columns = [  # T1 port, T2 starboard, T3 lateral, T4 vertical
        column([0.0, -d, 0.0], [1.0, 0.0, 0.0]),
        column([0.0, d, 0.0], [1.0, 0.0, 0.0]),
        column([h, 0.0, 0.0], [0.0, 1.0, 0.0]),
        column([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
    ]
    return {
        "mass": mass, "gravity": gravity, "inertia": inertia, "r_g": np.zeros(3), "r_b": r_b,
        "net_buoyancy": 0.0, "added": added, "munk_moments": False,
        "linear": np.array([-1.576, -1.046, -0.03852, k_p, m_q, n_r]),
        "quadratic": np.array([-24.7, -53.38, -74.09, 0.0, 0.0, n_rr]),
        "columns": columns, "t_max": t_max, "time_constant": 0.1, "xi": xi,
    }


def skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def mass_matrices(p):
    m_rb = np.zeros((6, 6))
    s = skew(p["r_g"])
    m_rb[:3, :3] = np.eye(3) * p["mass"]
    m_rb[:3, 3:] = -p["mass"] * s
    m_rb[3:, :3] = p["mass"] * s
    m_rb[3:, 3:] = p["inertia"]
    m_a = np.diag(-p["added"])
    return m_rb, m_a


MUNK_ENTRIES = [(5, 0), (0, 5), (5, 1), (1, 5), (4, 0), (0, 4), (4, 2), (2, 4),
                (3, 1), (1, 3), (3, 2), (2, 3)]


def coriolis_force(mass, nu):
    a = mass @ nu
    f1 = np.cross(nu[3:], a[:3])
    f2 = np.cross(nu[:3], a[:3]) + np.cross(nu[3:], a[3:])
    return np.concatenate([f1, f2])


def added_mass_coriolis_force(p, m_a, nu):
    a = m_a @ nu
    c = np.zeros((6, 6))
    c[:3, 3:] = -skew(a[:3])
    c[3:, :3] = -skew(a[:3])
    c[3:, 3:] = -skew(a[3:])
    if not p["munk_moments"]:
        for i, j in MUNK_ENTRIES:
            c[i, j] = 0.0
    return c @ nu


def damping_force(p, nu):
    return -(p["linear"] + p["quadratic"] * np.abs(nu)) * nu


def restoring_level(p):
    w = p["mass"] * p["gravity"]
    b = w + p["net_buoyancy"]
    xg, yg, zg = p["r_g"]
    xb, yb, zb = p["r_b"]
    # Fossen 2011 Eq 4.6 at phi = theta = 0.
    return np.array([0.0, 0.0, -(w - b), -(yg * w - yb * b), (xg * w - xb * b), 0.0])


DOFS = [0, 1, 2, 5]


def level_kinetics(p, columns):
    """The coefficients of `src/ocp/level.rs`: the rates `[u_dot, v_dot, w_dot, r_dot]` of the
    level vehicle as a constant plus monomials of the velocities and the thrusts (no current:
    the thesis database has none)."""
    m_rb, m_a = mass_matrices(p)
    m_inv = np.linalg.inv(m_rb + m_a)

    def rates(f):
        return (m_inv @ f)[DOFS]

    def unit(j, s):
        nu = np.zeros(6)
        nu[DOFS[j]] = s
        return nu

    def quadratic_form(f):
        out = []
        for j in range(4):
            for k in range(j, 4):
                ej, ek = unit(j, 1.0), unit(k, 1.0)
                v = f(ej) if j == k else f(ej + ek) - f(ej) - f(ek)
                c = rates(v)
                if np.any(c != 0.0):
                    out.append((j, k, c))
        return out

    def damp(j, s):
        return -damping_force(p, unit(j, s))

    def quad(j):
        return (damp(j, 2.0) - 2.0 * damp(j, 1.0)) / 2.0

    return {
        "bias": rates(-restoring_level(p)),
        "rigid": quadratic_form(lambda nu: -coriolis_force(m_rb, nu)),
        "added": quadratic_form(lambda nu: -added_mass_coriolis_force(p, m_a, nu)),
        "linear": [rates(damp(j, 1.0) - quad(j)) for j in range(4)],
        "quadratic": [rates(quad(j)) for j in range(4)],
        "thrust": [rates(np.array(c)) for c in columns],
        "m_inv": m_inv, "m_rb": m_rb, "m_a": m_a,
    }


def full_rates(p, lk, v, t, columns):
    """The 6-DOF `nu_dot` at a level state, rows u, v, w, r (a check of `level_kinetics`)."""
    nu = np.array([v[0], v[1], v[2], 0.0, 0.0, v[3]])
    tau = sum(ti * np.array(c) for ti, c in zip(t, columns))
    rhs = (tau - coriolis_force(lk["m_rb"], nu) - added_mass_coriolis_force(p, lk["m_a"], nu)
           - damping_force(p, nu) - restoring_level(p))
    return (lk["m_inv"] @ rhs)[DOFS]


def rates_of(lk, v, t):
    """Level rates from the coefficients; works on numbers and CasADi symbols alike."""
    acc = [float(b) for b in lk["bias"]]

    def add(x, c):
        for i in range(4):
            if c[i] != 0.0:
                acc[i] = acc[i] + float(c[i]) * x

    for j, k, c in lk["rigid"]:
        add(v[j] * v[k], c)
    for j, k, c in lk["added"]:
        add(v[j] * v[k], c)
    for j in range(4):
        add(v[j], lk["linear"][j])
        add(fabs(v[j]) * v[j], lk["quadratic"][j])
    for ti, c in zip(t, lk["thrust"]):
        add(ti, c)
    return acc


def fabs(x):
    return ca.fabs(x) if isinstance(x, (ca.SX, ca.MX)) else abs(x)


# ---------------------------------------------------------------------------------------------
# The posed problem: src/db/grid.rs, src/ocp/problem.rs, src/ocp/seed.rs.
# ---------------------------------------------------------------------------------------------

THESIS_GRID = {
    "distances_m": [40.0, 20.0, 3.0],
    "headings_deg": [90.0, 45.0, 10.0, 5.0, 1.0],
    "initial_speeds": [0.0, 0.65, 1.3],
    "final_speeds": [0.0, 0.65, 1.3],
}
# OcpSettings::default() (the thesis build's): the time rule, the tolerance, the mesh, the box.
TIME_RULE = {"cruise_min": 0.4, "cruise_max": 1.2, "turn_allowance": 0.25, "accel_time": 4.0,
             "turn_rate": math.radians(10.0)}
DT = 0.05
TOLERANCE = {"position": 0.5, "heading_deg": 1.0, "speed": 0.05}
MAX_INTERVAL, MIN_INTERVALS, MAX_SUBSTEP = 2.0, 40, 0.1
TERMINAL_BOX = {"position": 0.03, "heading_deg": 0.2, "speed": 0.01, "yaw_rate_deg": 0.5}
RELAXED_BOX = {"position": 0.6 * TOLERANCE["position"],
               "heading_deg": 0.8 * TOLERANCE["heading_deg"],
               "speed": 0.8 * TOLERANCE["speed"], "yaw_rate_deg": 0.5}


def wrap_pi(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def grid_case(index, grid=THESIS_GRID):
    nf, ni, nh = (len(grid["final_speeds"]), len(grid["initial_speeds"]),
                  len(grid["headings_deg"]))
    kf, ki = index % nf, (index // nf) % ni
    kh, kd = (index // (nf * ni)) % nh, index // (nf * ni * nh)
    d = grid["distances_m"][kd]
    psi = math.radians(grid["headings_deg"][kh])
    start = {"x": 0.0, "y": 0.0, "u": grid["initial_speeds"][ki], "psi": 0.0}
    target = {"x": d * math.cos(psi), "y": d * math.sin(psi), "u": grid["final_speeds"][kf],
              "psi": psi}
    key = "d=%g,psi=%g,ui=%g,uf=%g" % (d, grid["headings_deg"][kh], grid["initial_speeds"][ki],
                                       grid["final_speeds"][kf])
    return key, start, target


def surge_drag(p, u):
    return -(p["linear"][0] * u + p["quadratic"][0] * abs(u) * u)


FULL_SURGE_FORCE = 44.0  # Allocator::max_force(Surge): 2 T_max on the DST-R-100-4
SURGE_UNIT = [0.5, 0.5, 0.0]  # Allocator::unit(Surge) on T1..T3: the forward pair's halves


def top_speed(p):
    lo, hi = 0.0, 10.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if surge_drag(p, mid) < FULL_SURGE_FORCE:
            lo = mid
        else:
            hi = mid
    return lo


def accelerate_over(p, u0, d):
    m = p["mass"] - p["added"][0]

    def acc(u):
        return (FULL_SURGE_FORCE - surge_drag(p, u)) / m

    u, x, h = u0, 0.0, 0.01
    for _ in range(100_000):
        if x >= d:
            break
        k1 = acc(u)
        k2 = acc(u + 0.5 * h * k1)
        k3 = acc(u + 0.5 * h * k2)
        k4 = acc(u + h * k3)
        x += h * u + h * h / 6.0 * (k1 + k2 + k3)
        u += h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
    return u


def reachable_boundaries(p, start, target):
    u_top = min(U_MAX, top_speed(p)) - 0.5 * TOLERANCE["speed"]
    start = dict(start, u=min(start["u"], u_top))
    d = math.hypot(target["x"] - start["x"], target["y"] - start["y"])
    reach = accelerate_over(p, start["u"], 0.5 * d)
    target = dict(target, u=min(target["u"], u_top, max(reach, start["u"])))
    return start, target


def horizon(start, target):
    r = TIME_RULE
    d = math.hypot(target["x"] - start["x"], target["y"] - start["y"])
    bearing = math.atan2(target["y"] - start["y"], target["x"] - start["x"])
    turn = abs(wrap_pi(bearing - start["psi"])) + abs(wrap_pi(target["psi"] - bearing))
    cruise = min(max((start["u"] + target["u"]) / 2.0, r["cruise_min"]), r["cruise_max"])
    path_time = d * (1.0 + r["turn_allowance"] * turn / math.pi) / cruise
    t = (max(path_time, turn / r["turn_rate"])
         + r["accel_time"] * abs(target["u"] - start["u"]) / U_MAX)
    return max(math.floor(t / DT + 0.5), 1.0) * DT  # Rust's f64::round: half away from 0


def heading_box(start, target):
    bearing = math.atan2(target["y"] - start["y"], target["x"] - start["x"])
    b = start["psi"] + wrap_pi(bearing - start["psi"])
    f = start["psi"] + wrap_pi(target["psi"] - start["psi"])
    return (min(start["psi"], b, f) - math.pi / 2.0, max(start["psi"], b, f) + math.pi / 2.0)


def pose(p, index, relaxed=False):
    """Case `index` as the interior-point stage poses it."""
    key, start, target = grid_case(index)
    start, target = reachable_boundaries(p, start, target)
    t_f = horizon(start, target)
    n = max(math.ceil(t_f / MAX_INTERVAL), MIN_INTERVALS)
    h = t_f / n
    m = max(math.ceil(h / MAX_SUBSTEP), 1)
    psi_lo, psi_hi = heading_box(start, target)
    psi_f = start["psi"] + wrap_pi(target["psi"] - start["psi"])
    tb = RELAXED_BOX if relaxed else TERMINAL_BOX

    def around(v, r, lo=-math.inf, hi=math.inf):
        a, b = max(v - r, lo), min(v + r, hi)
        return (a, max(b, a))

    terminal = {
        "x": around(target["x"], tb["position"]),
        "y": around(target["y"], tb["position"]),
        "psi": around(psi_f, math.radians(tb["heading_deg"]), psi_lo, psi_hi),
        "u": around(target["u"], tb["speed"], 0.0, U_MAX),
        "r": around(0.0, math.radians(tb["yaw_rate_deg"])),
    }
    return {"index": index, "key": key, "start": start, "target": target, "t_f": t_f, "n": n,
            "h": h, "substeps": m, "psi_box": (psi_lo, psi_hi), "psi_f": psi_f,
            "terminal": terminal, "relaxed": relaxed}


# ---------------------------------------------------------------------------------------------
# The transcription: src/ocp/transcription.rs, src/ocp/plant.rs (ReducedModel::advance).
# ---------------------------------------------------------------------------------------------

NX, NU = 9, 3  # node state [x, y, psi, u, v, r, T1, T2, T3]; commands [c1, c2, c3]
IX, IY, IPSI, IU, IV, IR = range(6)


def effort(t, eps):
    """`|T|^1.5`, smoothed for `eps > 0` (module docs)."""
    if eps > 0.0:
        return (t * t + eps * eps) ** 0.75 - eps ** 1.5
    return ca.fabs(t) ** 1.5


def interval_function(p, lk, m, eps, opts=None):
    """`(X_k, c_k, h) -> (X_{k+1}, E_k)`: `m` RK4 substeps of `q` with the lag's exact thrusts,
    the exact lag, and the interval's energy by two-point Gauss-Legendre quadrature. With JIT
    options, CasADi compiles it and every derivative function made of it (its Jacobian, the
    directional derivatives of the Lagrangian's Hessian) when they are first made."""
    x = ca.SX.sym("X", NX)
    c = ca.SX.sym("c", NU)
    h = ca.SX.sym("h")
    tau = p["time_constant"]
    t0 = x[6:9]
    hs = h / m

    def thrust_at(t):
        lw = ca.exp(-t / tau)
        return lw * t0 + (1.0 - lw) * c

    def qdot(q, t):
        psi, u, v, r = q[IPSI], q[IU], q[IV], q[IR]
        s, co = ca.sin(psi), ca.cos(psi)
        du, dv, _, dr = rates_of(lk, [u, v, 0.0, r], [t[0], t[1], t[2]])
        return ca.vertcat(u * co - v * s, u * s + v * co, r, du, dv, dr)

    q = x[0:6]
    for j in range(m):
        ts = j * hs
        ta, tm, tb = thrust_at(ts), thrust_at(ts + 0.5 * hs), thrust_at(ts + hs)
        k1 = qdot(q, ta)
        k2 = qdot(q + 0.5 * hs * k1, tm)
        k3 = qdot(q + 0.5 * hs * k2, tm)
        k4 = qdot(q + hs * k3, tb)
        q = q + (k1 + 2.0 * (k2 + k3) + k4) * (hs / 6.0)
    e = 0.0
    for g in GAUSS:
        tg = thrust_at(g * h)
        e = e + sum(effort(tg[i], eps) for i in range(NU))
    e = p["xi"] * 0.5 * h * e
    return ca.Function("interval_%d" % m, [x, c, h], [ca.vertcat(q, thrust_at(h)), e],
                       ["X", "c", "h"], ["X_next", "E"], opts or {})


def exact_energy(p, sol_x, sol_c, h):
    """The energy with the exact `|T|^1.5` (Transcription::energy)."""
    e = 0.0
    for k in range(sol_c.shape[0]):
        for g in GAUSS:
            lw = math.exp(-g * h / p["time_constant"])
            tg = lw * sol_x[k, 6:9] + (1.0 - lw) * sol_c[k]
            e += float(np.sum(np.abs(tg) ** 1.5))
    return p["xi"] * 0.5 * h * e


JIT_DIRECTORY = tempfile.mkdtemp(prefix="casadi-jit-") + os.sep
atexit.register(shutil.rmtree, JIT_DIRECTORY, True)


def jit_options(args):
    """CasADi's JIT through the shell compiler: gcc with `--jit-flags` (default -O1)."""
    return {"jit": True, "compiler": "shell", "jit_cleanup": True,
            "jit_options": {"compiler": "gcc", "flags": args.jit_flags.split(),
                            "directory": JIT_DIRECTORY, "verbose": False}}


class Structure:
    """One parametric NLP for `n` intervals of `m` substeps, built and compiled once."""

    def __init__(self, f, n, m, args):
        self.n, self.m = n, m
        h = ca.MX.sym("h")
        xs = [ca.MX.sym("X%d" % k, NX) for k in range(n + 1)]
        cs = [ca.MX.sym("c%d" % k, NU) for k in range(n)]
        w, g, equality, energy = [], [], [], 0
        for k in range(n):
            w += [xs[k], cs[k]]
            if k == 0:  # the start state, a path equality of stage 0
                g.append(xs[0])
                equality += [True] * NX
            x_next, e_k = f(xs[k], cs[k], h)
            g.append(xs[k + 1] - x_next)  # the dynamics, in FATROP's stage form
            equality += [True] * NX
            energy = energy + e_k
        w.append(xs[n])
        self.nw = (n + 1) * NX + n * NU
        nlp = {"x": ca.vertcat(*w), "p": h, "f": energy, "g": ca.vertcat(*g)}
        opts = {"print_time": False, "record_time": True}
        if args.solver == "fatrop":
            opts.update({"structure_detection": "auto", "equality": equality,
                         "fatrop": {"print_level": 10 if args.verbose else 0}})
            if args.tol:
                opts["fatrop"]["tol"] = args.tol
        else:
            opts.update({"ipopt": {"print_level": 5 if args.verbose else 0, "sb": "yes"}})
            if args.tol:
                opts["ipopt"]["tol"] = args.tol
        if args.expand:
            opts["expand"] = True
        if args.jit == "nlp":
            opts.update(jit_options(args))
        t = time.perf_counter()
        self.solver = ca.nlpsol("ocp_n%d_m%d" % (n, m), args.solver, nlp, opts)
        self.build_seconds = time.perf_counter() - t
        self.ng = nlp["g"].shape[0]

    def index(self, k):
        """Offset of node `k`'s state in the decision vector (the commands follow it)."""
        return k * (NX + NU)


def bounds_and_guess(p, case, st):
    """`lbx, ubx, lbg, ubg` and the straight-line initial guess of one case."""
    n = st.n
    inf = math.inf
    lbx, ubx = np.full(st.nw, -inf), np.full(st.nw, inf)
    x0 = np.zeros(st.nw)
    s, t = case["start"], case["target"]
    t_trim = [v * surge_drag(p, s["u"]) for v in SURGE_UNIT]
    start = np.array([s["x"], s["y"], s["psi"], s["u"], 0.0, 0.0] + t_trim)
    psi_lo, psi_hi = case["psi_box"]
    tmax = p["t_max"]
    for k in range(n + 1):
        o = st.index(k)
        if 1 <= k < n:
            lbx[o + IU], ubx[o + IU] = 0.0, U_MAX
            lbx[o + IPSI], ubx[o + IPSI] = psi_lo, psi_hi
        if k == n:
            tb = case["terminal"]
            for i, name in [(IX, "x"), (IY, "y"), (IPSI, "psi"), (IU, "u"), (IR, "r")]:
                lbx[o + i], ubx[o + i] = tb[name]
        if k < n:
            lbx[o + NX:o + NX + NU], ubx[o + NX:o + NX + NU] = -tmax, tmax
        # The straight line (module docs).
        fr = k / n
        uk = s["u"] + fr * (t["u"] - s["u"])
        x0[o:o + NX] = [s["x"] + fr * (t["x"] - s["x"]), s["y"] + fr * (t["y"] - s["y"]),
                        s["psi"] + fr * (case["psi_f"] - s["psi"]), uk, 0.0, 0.0,
                        *[v * surge_drag(p, uk) for v in SURGE_UNIT]]
        if k < n:
            u_next = s["u"] + (k + 1) / n * (t["u"] - s["u"])
            x0[o + NX:o + NX + NU] = [v * surge_drag(p, u_next) for v in SURGE_UNIT]
    x0[0:NX] = start
    lbg, ubg = np.zeros(st.ng), np.zeros(st.ng)
    lbg[0:NX], ubg[0:NX] = start, start
    return lbx, ubx, lbg, ubg, x0


def entry_guess(f, case, st, x0, entry):
    """The entry's stored commands simulated through the interval map from the start state:
    rov-oc's solution as a point of this NLP (`--guess entry`, a check of the formulation,
    not for timing)."""
    w = np.array(x0)
    x = w[0:NX]
    for k, c in enumerate(entry["solution"]["commands_n"]):
        c = np.array(c[:NU])
        o = st.index(k)
        w[o:o + NX], w[o + NX:o + NX + NU] = x, c
        x_next, _ = f(x, c, case["h"])
        x = np.array(x_next).ravel()
    w[st.index(st.n):st.index(st.n) + NX] = x
    return w


def unpack(st, w):
    w = np.asarray(w).ravel()
    xs = np.array([w[st.index(k):st.index(k) + NX] for k in range(st.n + 1)])
    cs = np.array([w[st.index(k) + NX:st.index(k) + NX + NU] for k in range(st.n)])
    return xs, cs


def box_violation(case, st, w, lbx, ubx):
    w = np.asarray(w).ravel()
    return float(max(0.0, np.max(lbx - w), np.max(w - ubx)))


# ---------------------------------------------------------------------------------------------
# The rov-oc entries.
# ---------------------------------------------------------------------------------------------

def check_level_kinetics(p, lk, columns, samples=200):
    """The largest difference between the level rates from the coefficients and the 6-DOF
    `nu_dot` at random level states (as the test of `src/ocp/level.rs`)."""
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(samples):
        v = [rng.uniform(-0.5, 1.4), rng.uniform(-0.5, 0.5), 0.0, rng.uniform(-0.6, 0.6)]
        t = rng.uniform(-22.0, 22.0, len(columns))
        got = np.array(rates_of(lk, v, t))
        want = full_rates(p, lk, v, t, columns)
        worst = max(worst, float(np.max(np.abs(got - want) / (1.0 + np.abs(want)))))
    return worst


def check_plant(p, lk, case, entry):
    """The entry's stored commands simulated through the interval map (uncompiled, exact
    `|T|^1.5`): the largest difference from the entry's terminal state (x, y, psi, u) and the
    relative difference of the energy."""
    f = interval_function(p, lk, case["substeps"], 0.0)
    s = case["start"]
    x = np.array([s["x"], s["y"], s["psi"], s["u"], 0.0, 0.0]
                 + [v * surge_drag(p, s["u"]) for v in SURGE_UNIT])
    e = 0.0
    for c in entry["solution"]["commands_n"]:
        x_next, e_k = f(x, c[:NU], case["h"])
        x, e = np.array(x_next).ravel(), e + float(e_k)
    t = entry["solution"]["terminal"]
    want = [t["x_m"], t["y_m"], math.radians(t["psi_deg"]), t["u_mps"]]
    e_want = entry["solution"]["energy_j"]
    return float(np.max(np.abs(x[:4] - want))), (e - e_want) / e_want


def read_entry(binary, db, index):
    out = subprocess.run([binary, "db", "show", db, "--case", str(index), "--json"],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def check_posed(case, entry):
    """Differences between the case as posed here and the entry's `problem` block."""
    pr = entry["problem"]
    got = {"from.u": case["start"]["u"], "to.u": case["target"]["u"],
           "to.x": case["target"]["x"], "to.y": case["target"]["y"],
           "to.psi_deg": math.degrees(case["target"]["psi"]), "t_f": case["t_f"],
           "intervals": case["n"], "interval_s": case["h"],
           "psi_lo_deg": math.degrees(case["psi_box"][0]),
           "psi_hi_deg": math.degrees(case["psi_box"][1])}
    want = {"from.u": pr["from"]["u_mps"], "to.u": pr["to"]["u_mps"], "to.x": pr["to"]["x_m"],
            "to.y": pr["to"]["y_m"], "to.psi_deg": pr["to"]["psi_deg"], "t_f": pr["t_f_s"],
            "intervals": pr["transcription"]["intervals"],
            "interval_s": pr["transcription"]["interval_s"],
            "psi_lo_deg": pr["bounds"]["psi_deg"][0], "psi_hi_deg": pr["bounds"]["psi_deg"][1]}
    return {k: (got[k], want[k]) for k in got if abs(got[k] - want[k]) > 1e-9 * (1 + abs(want[k]))}


# ---------------------------------------------------------------------------------------------
# The run.
# ---------------------------------------------------------------------------------------------

def parse_cases(text):
    if text == "all":
        return list(range(135))
    out = [int(v) for v in text.split(",") if v.strip()]
    for i in out:
        if not 0 <= i < 135:
            sys.exit("case %d: the thesis grid has cases 0..134" % i)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default="all", help="all, or flat indices i,j,k (default all)")
    ap.add_argument("--solver", choices=["fatrop", "ipopt"], default="fatrop")
    ap.add_argument("--jit", choices=["interval", "nlp", "none"], default="interval",
                    help="what is JIT-compiled: the interval map and its derivatives (default), "
                         "the NLP's whole oracle functions, or nothing")
    ap.add_argument("--no-jit", dest="jit", action="store_const", const="none",
                    help="the same as --jit none")
    ap.add_argument("--jit-flags", default="-O1",
                    help="gcc flags of the JIT (default -O1: module docs)")
    ap.add_argument("--expand", action="store_true",
                    help="expand the whole NLP to SX (the code grows with n M: impractical to "
                         "JIT-compile beyond M = 1)")
    ap.add_argument("--eps", type=float, default=1e-3,
                    help="smoothing of |T|^1.5 (N; default 1e-3)")
    ap.add_argument("--tol", type=float, default=1e-6,
                    help="the solver's tolerance (default 1e-6: module docs; 0 for the "
                         "solver's own, 1e-8)")
    ap.add_argument("--guess", choices=["straight", "entry"], default="straight",
                    help="initial guess: the straight line (default), or the rov-oc entry's "
                         "commands simulated (a check that the entry is a local optimum of this "
                         "NLP; needs the entries; not for timing)")
    ap.add_argument("--check-plant", action="store_true",
                    help="only simulate each entry's commands through the interval map and "
                         "compare its terminal state and energy with the entry's, then exit")
    ap.add_argument("--rov-oc", default=None,
                    help="rov-oc binary whose entries are compared (default $ROV_OC, else "
                         "target/release/rov-oc of this repository, else rov-oc on PATH); "
                         "'none' to skip")
    ap.add_argument("--db", default=None,
                    help="database file (default database/thesis.rovdb beside this script)")
    ap.add_argument("--json", action="store_true", help="one JSON document on stdout")
    ap.add_argument("--verbose", action="store_true", help="the solver's own output")
    args = ap.parse_args(argv)
    cases = parse_cases(args.cases)
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    db = args.db or os.path.join(root, "database", "thesis.rovdb")
    binary = args.rov_oc or os.environ.get("ROV_OC")
    if binary is None:
        built = os.path.join(root, "target", "release", "rov-oc")
        binary = built if os.path.exists(built) else shutil.which("rov-oc")
    compare = binary is not None and binary != "none"
    if compare and not os.path.exists(binary):
        sys.exit("no rov-oc binary at %s (--rov-oc BINARY, or --rov-oc none)" % binary)
    if not compare:
        print("no rov-oc binary: the entries are not compared", file=sys.stderr)
    if (args.guess == "entry" or args.check_plant) and not compare:
        sys.exit("--guess entry and --check-plant need the rov-oc entries (--rov-oc BINARY)")
    log = sys.stderr if args.json else sys.stdout

    p = dst_r100_4()
    lk = level_kinetics(p, p["columns"][:3])
    worst = check_level_kinetics(p, lk, p["columns"][:3])
    if worst > 1e-12:
        sys.exit("the level kinetics differ from the 6-DOF model by %g" % worst)
    entries = {}
    if compare:
        for i in cases:
            entries[i] = read_entry(binary, db, i)
    posed = {}
    for i in cases:
        relaxed = compare and entries[i]["attempts"] > 1
        posed[i] = pose(p, i, relaxed)
        if compare:
            d = check_posed(posed[i], entries[i])
            if d:
                sys.exit("case %d is posed differently from its entry: %s" % (i, d))
            if args.check_plant:
                dq, de = check_plant(p, lk, posed[i], entries[i])
                print("plant check %3d %-28s terminal state within %.1e, energy %+.1e" %
                      (i, posed[i]["key"], dq, de), file=log, flush=True)
    if args.check_plant:
        return 0

    # Compile every structure first (its wall time is the compile time).
    # The interval map per M (with --jit interval compiled here, its derivatives when the
    # solvers are made), the NLP solver per (n, M).
    intervals, structures, compile_seconds = {}, {}, 0.0
    f_opts = jit_options(args) if args.jit == "interval" else {}
    for i in cases:
        n, m = posed[i]["n"], posed[i]["substeps"]
        t = time.perf_counter()
        if m not in intervals:
            intervals[m] = interval_function(p, lk, m, args.eps, f_opts)
        if (n, m) not in structures:
            structures[(n, m)] = Structure(intervals[m], n, m, args)
            seconds = time.perf_counter() - t
            compile_seconds += seconds
            print("built n=%d M=%d in %.1f s" % (n, m, seconds), file=log, flush=True)

    rows = []
    solver_wall = solver_proc = 0.0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    for i in cases:
        case = posed[i]
        st = structures[(case["n"], case["substeps"])]
        lbx, ubx, lbg, ubg, x0 = bounds_and_guess(p, case, st)
        if args.guess == "entry":
            x0 = entry_guess(intervals[case["substeps"]], case, st, x0, entries[i])
        res = st.solver(x0=x0, p=case["h"], lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        stats = st.solver.stats()
        w = np.array(res["x"]).ravel()
        xs, cs = unpack(st, w)
        g = np.array(res["g"]).ravel()
        row = {
            "index": i, "key": case["key"], "n": case["n"], "substeps": case["substeps"],
            "t_f": case["t_f"], "relaxed_box": case["relaxed"],
            "success": bool(stats.get("success", False)),
            "status": str(stats.get("return_status", stats.get("unified_return_status", ""))),
            "iterations": int(stats.get("iter_count", -1)),
            "t_wall_total": float(stats.get("t_wall_total", float("nan"))),
            "t_proc_total": float(stats.get("t_proc_total", float("nan"))),
            "energy_j": exact_energy(p, xs, cs, case["h"]),
            "objective_j": float(res["f"]),
            "box_violation": box_violation(case, st, w, lbx, ubx),
            "defect": float(np.max(np.abs(g[NX:]))),
        }
        solver_wall += row["t_wall_total"]
        solver_proc += row["t_proc_total"]
        if compare:
            e = entries[i]["solution"]["energy_j"]
            row["rov_oc_energy_j"] = e
            row["relative_difference"] = (row["energy_j"] - e) / e
        rows.append(row)
        if not args.json:
            print_row(row, compare)
    cpu = time.process_time() - cpu0
    wall = time.perf_counter() - wall0

    diffs = [abs(r["relative_difference"]) for r in rows if "relative_difference" in r]
    summary = {
        "solver": args.solver, "jit": args.jit, "expand": args.expand, "eps": args.eps,
        "tol": args.tol, "casadi": ca.__version__, "cases": len(rows),
        "converged": sum(r["success"] for r in rows),
        "structures": len(structures),
        "compile_wall_s": compile_seconds,
        "solver_t_wall_total_s": solver_wall,
        "solver_t_proc_total_s": solver_proc,
        "solve_loop_process_cpu_s": cpu,
        "solve_loop_wall_s": wall,
        "iterations": sum(r["iterations"] for r in rows),
        "max_abs_relative_difference": max(diffs) if diffs else None,
        "median_relative_difference": (float(np.median([r["relative_difference"] for r in rows
                                                        if "relative_difference" in r]))
                                       if diffs else None),
    }
    if args.json:
        json.dump({"summary": summary, "cases": rows}, sys.stdout, indent=1)
        print()
    else:
        print()
        for k, v in summary.items():
            print("%-30s %s" % (k, v))
    return 0 if summary["converged"] == len(rows) else 1


def print_row(r, compare):
    cmp = ""
    if compare:
        cmp = "  rov-oc %9.3f J  %+8.3f %%" % (r["rov_oc_energy_j"], 100 * r["relative_difference"])
    print("%3d %-28s n=%2d M=%2d %-5s %4d it %7.3f s wall %7.3f s proc  E %9.3f J%s  "
          "box %.1e defect %.1e" % (r["index"], r["key"], r["n"], r["substeps"],
                                     "ok" if r["success"] else "FAIL", r["iterations"],
                                     r["t_wall_total"], r["t_proc_total"], r["energy_j"], cmp,
                                     r["box_violation"], r["defect"]), flush=True)


if __name__ == "__main__":
    sys.exit(main())
