#!/usr/bin/env python3
"""Generates aero/data/naca0012.csv: a NACA 0012 polar over -180...180 deg.

    scripts/make_naca0012_polar.py [--re 1e6] [--ncrit 9] [--out aero/data/naca0012.csv]

Needs /usr/bin/python3 (standard library only), the Debian package `xfoil` and a C compiler
(see below). The build and the tests do not run this script: the table it wrote is committed.

1. Attached range: XFOIL 6.99, NACA 0012 from its built-in generator (NACA 0012, 160 panels,
   PANE), viscous at the given Reynolds number, Mach 0, free transition with e^N (Ncrit), two
   sweeps from 0 deg in steps of 0.25 deg, one up to +20 and one down to -20 deg (each sweep
   starts from the converged boundary layer of the previous point). Points where XFOIL does not
   converge are left out by XFOIL itself. The sweeps are kept as computed (not mirrored), so the
   symmetry of the table is a check of XFOIL, not a construction.

2. The junction on each side is the stall point: the angle of the largest |cl| of that sweep,
   alpha_s, with cl_s, cd_s, cm_s there. XFOIL points beyond it are discarded.

3. Post stall (Viterna & Corrigan 1982, in the form of NREL's AirfoilPrep), on the positive side
   (the negative side is the same with cl and cm odd and cd even in alpha, each side from its own
   junction values):
     cd_max = 1.11 + 0.018 AR, AR = 50 (the AirfoilPrep cap, a 2-D section): cd_max = 2.01
     A1 = cd_max / 2,  A2 = (cl_s - cd_max sin(a_s) cos(a_s)) sin(a_s) / cos(a_s)^2
     B1 = cd_max,      B2 = (cd_s - cd_max sin(a_s)^2) / cos(a_s)
     a_s <= a <= 90:        cl_V(a) = A1 sin(2a) + A2 cos(a)^2 / sin(a)
                            cd_V(a) = B1 sin(a)^2 + B2 cos(a)
     90 < a <= 180 - a_s:   cl = -0.7 cl_V(180 - a),  cd = cd_V(180 - a)   (trailing edge first)
     180 - a_s < a <= 180:  cl = 0.7 cl_s (a - 180) / a_s   (linear to 0 at 180)
                            cd = cd_s + (cd_180 - cd_s) (a - (180 - a_s)) / a_s, cd_180 = 0.025
                            (the order of Sheldahl & Klimas's NACA 0012 drag at 180 deg)
   Both pieces are continuous at a_s (cl_V(a_s) = cl_s, cd_V(a_s) = cd_s), at 90 deg and at
   180 - a_s; cl and cm are 0 at +-180 deg.
   Moment about the quarter chord (AirfoilPrep's centre-of-pressure model, with the offset at
   the junction blended out by 90 deg so that cm is continuous there):
     cn = cl cos(a) + cd sin(a),  cm_fp(a) = -cn (0.25 - 0.175 (1 - 2 a / 180))   (a in deg)
     a_s <= a <= 90:  cm = cm_fp(a) + (cm_s - cm_fp(a_s)) (90 - a) / (90 - a_s)
     a > 90:          cm = cm_fp(a)
   Rows are written every 1 deg from the junction to 180 deg.

Why a C compiler: Debian's xfoil 6.99 is built with gfortran floating-point traps enabled
(-ffpe-trap) and aborts with SIGFPE in its first panel solve. This script builds a two-line
shared library that replaces _gfortran_set_fpe with a no-op and runs xfoil with it in
LD_PRELOAD, so xfoil runs with the IEEE defaults of upstream builds.

Table format: see the header this script writes (the C++ reader is swirl::aero::Polar).
"""
import math
import os
import shutil
import subprocess
import sys
import tempfile

if sys.executable != "/usr/bin/python3" and os.path.exists("/usr/bin/python3") and \
        os.environ.get("SWIRL_POLAR_REEXEC") != "1":
    os.environ["SWIRL_POLAR_REEXEC"] = "1"
    os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)

import argparse  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xfoil_shim  # noqa: E402

CD_MAX_AR = 50.0
CD_180 = 0.025
STEP_XFOIL = 0.25
LIMIT_XFOIL = 20.0


def die(msg):
    sys.stderr.write("make_naca0012_polar: " + msg + "\n")
    sys.exit(1)


def fpe_shim(tmp):
    try:
        return xfoil_shim.fpe_shim(tmp)
    except xfoil_shim.ShimError as e:
        die(str(e))


def run_xfoil(tmp, shim, re, ncrit, end):
    polar = os.path.join(tmp, "polar_%+d.txt" % int(end))
    if os.path.exists(polar):
        os.remove(polar)
    step = STEP_XFOIL if end > 0 else -STEP_XFOIL
    cmd = "\n".join([
        "PLOP", "G", "",          # graphics off
        "NACA 0012", "PANE",
        "OPER", "VISC %g" % re, "VPAR", "N %g" % ncrit, "",
        "ITER 300",
        "PACC", polar, "",
        "ASEQ 0 %g %g" % (end, step),
        "PACC", "", "QUIT", ""])
    env = dict(os.environ, LD_PRELOAD=shim)
    p = subprocess.run(["xfoil"], input=cmd, text=True, cwd=tmp, env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=600)
    if p.returncode != 0 or not os.path.exists(polar):
        die("xfoil failed (exit %d):\n%s" % (p.returncode, p.stdout[-2000:]))
    rows = []
    with open(polar) as f:
        lines = f.readlines()
    start = next(i for i, l in enumerate(lines) if l.strip().startswith("------")) + 1
    for l in lines[start:]:
        v = l.split()
        if len(v) >= 5:
            rows.append((float(v[0]), float(v[1]), float(v[2]), float(v[4])))
    if len(rows) < 20:
        die("xfoil converged only %d points towards %g deg" % (len(rows), end))
    return rows


def attached_side(rows, sign):
    """Rows of one sweep (alpha sign*>=0) up to its stall point; returns (rows, junction)."""
    rows = sorted([r for r in rows if sign * r[0] >= 0.0], key=lambda r: sign * r[0])
    k = max(range(len(rows)), key=lambda i: sign * rows[i][1])
    return rows[:k + 1], rows[k]


def viterna_positive(a_deg, a_s, cl_s, cd_s, cm_s):
    """Post-stall coefficients at a_deg in [a_s, 180] from the junction (a_s, cl_s, cd_s, cm_s)."""
    cd_max = 1.11 + 0.018 * CD_MAX_AR
    s, c = math.sin(math.radians(a_s)), math.cos(math.radians(a_s))
    A1, A2 = cd_max / 2, (cl_s - cd_max * s * c) * s / (c * c)
    B1, B2 = cd_max, (cd_s - cd_max * s * s) / c

    def clv(a):
        r = math.radians(a)
        return A1 * math.sin(2 * r) + A2 * math.cos(r) ** 2 / math.sin(r)

    def cdv(a):
        r = math.radians(a)
        return B1 * math.sin(r) ** 2 + B2 * math.cos(r)

    def cm_fp(a, cl, cd):
        r = math.radians(a)
        cn = cl * math.cos(r) + cd * math.sin(r)
        return -cn * (0.25 - 0.175 * (1 - 2 * a / 180.0))

    if a_deg <= 90.0:
        cl, cd = clv(a_deg), cdv(a_deg)
    elif a_deg <= 180.0 - a_s:
        cl, cd = -0.7 * clv(180.0 - a_deg), cdv(180.0 - a_deg)
    else:
        cl = 0.7 * cl_s * (a_deg - 180.0) / a_s
        cd = cd_s + (CD_180 - cd_s) * (a_deg - (180.0 - a_s)) / a_s
    cm = cm_fp(a_deg, cl, cd)
    if a_deg <= 90.0:
        cm += (cm_s - cm_fp(a_s, cl_s, cd_s)) * (90.0 - a_deg) / (90.0 - a_s)
    return cl, cd, cm


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--re", type=float, default=1.0e6)
    ap.add_argument("--ncrit", type=float, default=9.0)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", "aero", "data", "naca0012.csv"))
    a = ap.parse_args()
    if shutil.which("xfoil") is None:
        die("xfoil not found: apt-get install xfoil")
    with tempfile.TemporaryDirectory() as tmp:
        shim = fpe_shim(tmp)
        up = run_xfoil(tmp, shim, a.re, a.ncrit, LIMIT_XFOIL)
        down = run_xfoil(tmp, shim, a.re, a.ncrit, -LIMIT_XFOIL)
    pos, jp = attached_side(up, +1)
    neg, jn = attached_side(down, -1)
    table = {}
    for r in neg + pos:
        table[round(r[0], 6)] = r[1:]
    for junction, sign in ((jp, 1.0), (jn, -1.0)):
        a_s = abs(junction[0])
        cl_s, cd_s, cm_s = sign * junction[1], junction[2], sign * junction[3]
        a_deg = math.floor(a_s) + 1.0
        while a_deg <= 180.0 + 1e-9:
            cl, cd, cm = viterna_positive(a_deg, a_s, cl_s, cd_s, cm_s)
            table[round(sign * a_deg, 6)] = (sign * cl, cd, sign * cm)
            a_deg += 1.0
    out = os.path.abspath(a.out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        f.write("# NACA 0012 polar, -180...180 deg. Format: swirl polar CSV (aero/include/swirl/aero/polar.hpp):\n")
        f.write("#   '#' starts a comment line; the first other line is the header; columns alpha_deg, cl, cd, cm\n")
        f.write("#   (any order; an optional 'reynolds' column splits the rows into Reynolds blocks);\n")
        f.write("#   alpha strictly increasing within a block, from -180 to 180 deg; cm about the quarter chord,\n")
        f.write("#   positive nose up.\n")
        f.write("# Generated by: scripts/make_naca0012_polar.py --re %g --ncrit %g\n" % (a.re, a.ncrit))
        f.write("# Attached range: XFOIL 6.99 (Debian), viscous, Re = %g, Mach 0, Ncrit = %g, 160 panels,\n" % (a.re, a.ncrit))
        f.write("#   sweeps 0 -> +-%g deg in %g deg steps, cut at the stall point of each side:\n" % (LIMIT_XFOIL, STEP_XFOIL))
        f.write("#   %+.2f deg (cl %.4f) and %+.2f deg (cl %.4f).\n" % (jn[0], jn[1], jp[0], jp[1]))
        f.write("# Beyond: Viterna-Corrigan (AirfoilPrep form, cd_max = %.2f, AR %g), trailing-edge-first branch\n"
                % (1.11 + 0.018 * CD_MAX_AR, CD_MAX_AR))
        f.write("#   0.7 cl, linear to cl = 0 and cd = %g at 180 deg; cm from the AirfoilPrep centre-of-pressure\n" % CD_180)
        f.write("#   model, blended to the XFOIL value at the junction (details in the script's docstring).\n")
        f.write("alpha_deg,cl,cd,cm\n")
        for k in sorted(table):
            cl, cd, cm = table[k]
            f.write("%.2f,%.5f,%.5f,%.5f\n" % (k + 0.0, cl + 0.0, cd + 0.0, cm + 0.0))
    print("wrote %s (%d rows; stall %+.2f / %+.2f deg)" % (out, len(table), jn[0], jp[0]))


if __name__ == "__main__":
    main()
