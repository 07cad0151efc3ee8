#!/usr/bin/env python3
"""Fit the T200 thruster's electrical power against bollard thrust, P = c |T|^p, per direction.

Input: Blue Robotics, "T200 Public Performance Data 10-20V", September 2019. By default the
tabulated 14 V and 16 V points in data/t200/t200_2019_14v_16v.csv; with --xlsx, any voltage
sheet of a user's own copy of the workbook (needs openpyxl). See data/t200/README.md.

Conventions (docs/bluerov2-heavy.md, "T200 power fit"):
  - thrust T = |force_kgf| * 9.80665 N (standard gravity; the workbook is in kgf);
  - power P = V * I, the supply voltage times the measured current (electrical input to the ESC);
  - forward = force > 0 (PWM 1500-1900 us), reverse = force < 0 (PWM 1100-1500 us);
  - the fit uses the points with T >= 10 % of that direction's largest thrust (10-100 %) and
    minimises the sum of squared relative errors (c T^p - P) / P, one point per PWM step;
  - 14.8 V (the 4S battery's nominal voltage) is not measured: its points are interpolated
    linearly in voltage between the 14 V and 16 V points of the same PWM (force and current),
    and P = 14.8 V * I. It is marked "interpolated" in the output.

Usage: python3 tools/t200_fit.py [--csv FILE | --xlsx FILE] [--voltage V ...] [--json]
"""
import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

G0 = 9.80665  # standard gravity, N per kgf
DEFAULT_CSV = Path(__file__).resolve().parent.parent / "data" / "t200" / "t200_2019_14v_16v.csv"
LOW_FRACTION = 0.10  # fit range starts at 10 % of the direction's thrust range


def read_csv(path):
    """{voltage: [(pwm, current_a, force_kgf), ...]} from the shipped table."""
    sheets = {}
    with open(path, newline="") as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        for r in rows:
            v = float(r["voltage_v"])
            sheets.setdefault(v, []).append(
                (int(r["pwm_us"]), float(r["current_a"]), float(r["force_kgf"])))
    return sheets


def read_xlsx(path):
    """The same from the workbook itself: sheets '10 V' ... '20 V', columns as published."""
    import openpyxl  # only needed for this path

    book = openpyxl.load_workbook(path, data_only=True)
    sheets = {}
    for ws in book.worksheets:
        if not ws.title.strip().endswith("V"):
            continue  # the "READ ME FIRST" sheet
        for r in ws.iter_rows(min_row=2, values_only=True):
            if r[0] is None:
                continue
            sheets.setdefault(float(r[3]), []).append((int(r[0]), float(r[2]), float(r[5])))
    return sheets


def interpolate(sheets, volts):
    """Points at `volts` from the two measured voltages around it, same PWM, linear in V."""
    lo = max(v for v in sheets if v <= volts)
    hi = min(v for v in sheets if v >= volts)
    if lo == hi:
        return sheets[lo]
    w = (volts - lo) / (hi - lo)
    a, b = dict((p, (i, f)) for p, i, f in sheets[lo]), dict((p, (i, f)) for p, i, f in sheets[hi])
    return [(p, (1 - w) * a[p][0] + w * b[p][0], (1 - w) * a[p][1] + w * b[p][1])
            for p in sorted(set(a) & set(b))]


def errors(c, p, t, pw):
    rel = (c * t**p - pw) / pw
    return float(np.max(np.abs(rel))), float(np.sqrt(np.mean(rel**2)))


def fit_direction(points, volts, sign):
    """Fit one direction; returns a dict of the figures reported in the docs."""
    t = np.array([abs(f) * G0 for _, _, f in points if f * sign > 0])
    pw = np.array([volts * i for _, i, f in points if f * sign > 0])
    t_max = float(t.max())
    keep = (t >= LOW_FRACTION * t_max) & (pw > 0)
    t, pw = t[keep], pw[keep]
    p0, lnc0 = np.polyfit(np.log(t), np.log(pw), 1)
    res = least_squares(lambda x: (np.exp(x[0]) * t**x[1] - pw) / pw, [lnc0, p0])
    c, p = float(np.exp(res.x[0])), float(res.x[1])
    a = t**1.5 / pw  # best c for the fixed exponent 1.5 (the thesis' law): argmin sum (c a - 1)^2
    c15 = float(a.sum() / (a * a).sum())
    return {
        "t_max_n": t_max,
        "p_at_t_max_w": float(pw[np.argmax(t)]),
        "n_points": int(t.size),
        "c": c, "p": p,
        "max_rel_err": errors(c, p, t, pw)[0], "rms_rel_err": errors(c, p, t, pw)[1],
        "c_p15": c15,
        "max_rel_err_p15": errors(c15, 1.5, t, pw)[0],
        "rms_rel_err_p15": errors(c15, 1.5, t, pw)[1],
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--csv", type=Path, default=DEFAULT_CSV, help="tabulated points (default)")
    src.add_argument("--xlsx", type=Path, help="your own copy of the Blue Robotics workbook")
    ap.add_argument("--voltage", type=float, nargs="+", default=[16.0, 14.8, 14.0])
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args(argv)
    sheets = read_xlsx(args.xlsx) if args.xlsx else read_csv(args.csv)
    out = []
    for v in args.voltage:
        if not min(sheets) <= v <= max(sheets):
            sys.exit(f"no data around {v} V (measured: {sorted(sheets)})")
        pts = interpolate(sheets, v)
        for name, sign in (("forward", 1), ("reverse", -1)):
            r = {"voltage_v": v, "interpolated": v not in sheets, "direction": name}
            r.update(fit_direction(pts, v, sign))
            out.append(r)
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print("V      dir      T_max/N  P(T_max)/W  n    c (W/N^p)  p       max err  RMS err  |"
          "  c (p=1.5)  max err  RMS err")
    for r in out:
        tag = "*" if r["interpolated"] else " "
        print(f"{r['voltage_v']:<5g}{tag} {r['direction']:<8} {r['t_max_n']:7.2f}  {r['p_at_t_max_w']:9.1f}"
              f"  {r['n_points']:3d}  {r['c']:9.4f}  {r['p']:.4f}  {100 * r['max_rel_err']:6.2f} %"
              f"  {100 * r['rms_rel_err']:5.2f} %  |  {r['c_p15']:8.4f}  {100 * r['max_rel_err_p15']:6.2f} %"
              f"  {100 * r['rms_rel_err_p15']:5.2f} %")
    print("* interpolated between the 14 V and 16 V points (not measured). Errors over 10-100 % "
          "of each direction's thrust range.")


if __name__ == "__main__":
    main()
