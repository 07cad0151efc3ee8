#!/usr/bin/env python3
"""Derived figures of the BlueROV2 Heavy preset, from the cited parameters (docs/bluerov2-heavy.md).

Prints: the 6x8 allocation matrix of the layout, the largest pure force/moment along each body
axis at full thrust (asymmetric T200 limits), the steady top speeds those give with the
von Benzon et al. (2022) and Wu (2018) damping, the LTI-equivalent damping, and the first-order
equivalent of von Benzon's third-order thruster response. No argument; numpy and scipy only.

Frame: body axes x forward, y starboard, z down (NED body frame), origin at the centre of
gravity. Thruster direction = the direction of the force on the vehicle when the T200 runs in
its forward (stronger) direction.
"""
import numpy as np
from scipy.optimize import linprog
from scipy.signal import lti, step

S = 1 / np.sqrt(2)
# Positions: Wu (2018) / von Benzon et al. (2022) Table A1 (same numbers in both).
# Directions: ArduSub SUB_FRAME_VECTORED_6DOF motor factors (AP_Motors6DOF.cpp).
LAYOUT = [  # (ArduSub motor, position_m, direction)
    (1, (0.156, 0.111, 0.085), (-S, S, 0.0)),
    (2, (0.156, -0.111, 0.085), (-S, -S, 0.0)),
    (3, (-0.156, 0.111, 0.085), (S, S, 0.0)),
    (4, (-0.156, -0.111, 0.085), (S, -S, 0.0)),
    (5, (0.120, 0.218, 0.0), (0.0, 0.0, 1.0)),
    (6, (0.120, -0.218, 0.0), (0.0, 0.0, 1.0)),
    (7, (-0.120, 0.218, 0.0), (0.0, 0.0, 1.0)),
    (8, (-0.120, -0.218, 0.0), (0.0, 0.0, 1.0)),
]
# T200 bollard limits (N), tools/t200_fit.py: 16 V measured, 14.8 V interpolated.
LIMITS = {"16 V": (51.44, 39.91), "14.8 V": (47.19, 36.66)}
VON_BENZON_T_MAX = 30.4  # their thrust polynomial at |input| = 1 (N)
DAMPING = {  # (linear, quadratic) magnitudes per DOF, surge..yaw (SI)
    "von Benzon 2022": ((13.7, 0.0, 33.0, 0.0, 0.8, 0.0), (141.0, 217.0, 190.0, 1.19, 0.47, 1.5)),
    "Wu 2018": ((4.03, 6.22, 5.18, 0.07, 0.07, 0.07), (18.18, 21.66, 36.99, 1.55, 1.55, 1.55)),
}
AXES = ["X (N)", "Y (N)", "Z (N)", "K (N m)", "M (N m)", "N (N m)"]


def allocation():
    """Column i = [d_i; r_i x d_i] (force and moment of a unit forward thrust of thruster i)."""
    cols = [np.concatenate([d, np.cross(r, d)]) for _, r, d in
            ((m, np.array(r), np.array(d)) for m, r, d in LAYOUT)]
    return np.array(cols).T


def max_along(b, axis, sign, fwd, rev):
    """Largest |tau[axis]| of the given sign with every other wrench component zero,
    -rev <= f_i <= fwd; returns the magnitude and the thrusts."""
    n = b.shape[1]
    others = [k for k in range(6) if k != axis]
    res = linprog(-sign * b[axis], A_eq=b[others], b_eq=np.zeros(5),
                  bounds=[(-rev, fwd)] * n, method="highs")
    return sign * float(b[axis] @ res.x), res.x


def top_speed(force, lin, quad):
    """Steady speed where lin*s + quad*s^2 = force (force >= 0)."""
    if quad == 0:
        return force / lin
    return (-lin + np.sqrt(lin * lin + 4 * quad * force)) / (2 * quad)


def thruster_lag():
    """von Benzon et al. (2022) thruster response (6136 s + 108700)/(s^3 + 89 s^2 + 9258 s + 108700)."""
    sys = lti([6136, 108700], [1, 89, 9258, 108700])
    t, y = step(sys, T=np.linspace(0, 1.0, 200001))
    t63 = t[np.argmax(y >= 1 - np.exp(-1))]
    t10, t90 = t[np.argmax(y >= 0.1)], t[np.argmax(y >= 0.9)]
    return sys.poles, t63, t90 - t10, float(y.max())


def main():
    b = allocation()
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    print("Allocation matrix (rows X Y Z K M N; columns ArduSub motors 1..8):")
    print(b)
    for label, (fwd, rev) in list(LIMITS.items()) + [("von Benzon 30.4 N", (VON_BENZON_T_MAX,) * 2)]:
        print(f"\nFull thrust, {label}: forward {fwd} N, reverse {rev} N per thruster")
        maxima = []
        for k, name in enumerate(AXES):
            pos, f = max_along(b, k, 1, fwd, rev)
            neg, _ = max_along(b, k, -1, fwd, rev)
            maxima.append((pos, neg))
            print(f"  {name:8s} +{pos:7.2f}  -{neg:7.2f}   thrusts at +: {np.round(f, 2)}")
        for dname, (lin, quad) in DAMPING.items():
            speeds = [(top_speed(p, lin[k], quad[k]), top_speed(m, lin[k], quad[k]))
                      for k, (p, m) in enumerate(maxima)]
            text = ", ".join(f"{n.split()[0]} {a:.3f}/{c:.3f}" for n, (a, c) in zip(AXES, speeds))
            print(f"  top speeds (+/-), {dname}: {text}  (m/s, rad/s)")
            if dname.startswith("von Benzon") and label in LIMITS:
                lti_eq = [-(lin[k] + quad[k] * min(speeds[k])) for k in range(6)]
                print(f"  LTI-equivalent damping (same force at the lower top speed): "
                      f"{np.round(lti_eq, 3)}")
    poles, t63, rise, peak = thruster_lag()
    print(f"\nvon Benzon thruster response: poles {np.round(poles, 2)}, 63 % of a step at "
          f"{t63 * 1000:.1f} ms, 10-90 % rise {rise * 1000:.1f} ms, peak {peak:.3f}")


if __name__ == "__main__":
    main()
