#!/usr/bin/env python3
"""Generates tests/data/naca0012_cp_inviscid.csv: inviscid Cp on NACA 0012 at 0 deg, from XFOIL.

    scripts/make_naca0012_cp.py [--panels 240] [--out tests/data/naca0012_cp_inviscid.csv]

Needs /usr/bin/python3 (standard library only), the Debian package `xfoil` and a C compiler
(see below). The build and the tests do not run this script: the table it wrote is committed.

1. Geometry: NACA 0012 exactly as swirl::aero::Airfoil::naca4(0, 0, 0.12) defines it
   (aero/include/swirl/aero/airfoil.hpp), closed trailing edge, uncambered:
     z_t(x) = 5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - 0.1036 x^4), t = 0.12
   (z_t(1) = 0: a sharp trailing edge). 121 points per side at x = (1 - cos(beta)) / 2, beta
   uniform in [0, pi] (clustered at the leading and trailing edges), written in Selig order
   (upper TE -> LE -> lower TE, the LE point shared: 241 points) and read with LOAD. The
   built-in NACA generator of XFOIL is not used: it has the open (0.1015) trailing edge.

2. XFOIL 6.99: PPAR N <panels> (default 240 panel nodes), PANE, OPER, inviscid (no VISC),
   Mach 0, ALFA 0 with CPWR (Cp at the panel nodes), PSAV (the panel nodes themselves) and
   ALFA 2; cl of both points from a PACC polar file (XFOIL 6.99 with graphics off prints no
   operating-point summary). Cp = 1 - (q / V_inf)^2.

3. Sides: XFOIL's node sequence runs upper TE -> LE -> lower TE. The leading-edge node iLE is
   the node of smallest x; nodes before it are upper, nodes after it lower, and iLE itself goes
   to the side of the sign of its y (to both sides if y = 0). CPWR of XFOIL 6.99 writes only
   x and Cp; y comes from a CPWR 'y' column where there is one (newer XFOIL), otherwise from
   PSAV (same nodes, same order: checked). The rows are x from CPWR (5 decimals, XFOIL's
   format) and Cp, upper from LE to TE, then lower from LE to TE. The upper/lower difference
   in the header is taken between mirror nodes (or by linear interpolation in x where the
   nodes do not mirror): a check of XFOIL, the table is not symmetrised.

Why a C compiler: Debian's xfoil 6.99 is built with gfortran floating-point traps enabled
(-ffpe-trap) and aborts with SIGFPE in its first panel solve. This script builds a two-line
shared library that replaces _gfortran_set_fpe with a no-op and runs xfoil with it in
LD_PRELOAD, so xfoil runs with the IEEE defaults of upstream builds.

Table format: see the header this script writes.
"""
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

if sys.executable != "/usr/bin/python3" and os.path.exists("/usr/bin/python3") and \
        os.environ.get("SWIRL_CP_REEXEC") != "1":
    os.environ["SWIRL_CP_REEXEC"] = "1"
    os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)

import argparse  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xfoil_shim  # noqa: E402

T = 0.12
A4 = 0.1036          # closed trailing edge (the project's default)
N_SIDE = 120         # intervals per side of the coordinate file: 2 * 120 + 1 = 241 points
ALPHAS = (0.0, 2.0)


def die(msg):
    sys.stderr.write("make_naca0012_cp: " + msg + "\n")
    sys.exit(1)


def fpe_shim(tmp):
    try:
        return xfoil_shim.fpe_shim(tmp)
    except xfoil_shim.ShimError as e:
        die(str(e))


def half_thickness(x):
    return 5.0 * T * (0.2969 * math.sqrt(x) - 0.1260 * x - 0.3516 * x ** 2
                      + 0.2843 * x ** 3 - A4 * x ** 4)


def write_coordinates(path):
    side = []
    for i in range(N_SIDE + 1):
        x = 0.5 * (1.0 - math.cos(math.pi * i / N_SIDE))
        side.append((x, max(half_thickness(x), 0.0)))   # z_t(1) = 0 up to rounding
    pts = [(x, z) for x, z in reversed(side)] + [(x, -z) for x, z in side[1:]]
    with open(path, "w") as f:
        f.write("NACA 0012 closed TE (swirl)\n")
        for x, z in pts:
            f.write("%.10f %.10f\n" % (x, z + 0.0))
    return len(pts)


def read_table(path, what):
    """Numeric rows of an XFOIL output file and the names of its '#' header line, if any."""
    if not os.path.exists(path):
        die("xfoil wrote no %s file" % what)
    names, rows = None, []
    with open(path) as f:
        for line in f:
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                names = s[1:].split()
                continue
            try:
                rows.append([float(v) for v in s.split()])
            except ValueError:
                continue
    if not rows:
        die("xfoil's %s file %s is empty" % (what, path))
    return names, rows


def run_xfoil(tmp, shim, panels):
    for name in ("cp.txt", "nodes.txt", "polar.txt"):
        if os.path.exists(os.path.join(tmp, name)):
            os.remove(os.path.join(tmp, name))
    cmd = "\n".join([
        "PLOP", "G", "",              # graphics off
        "LOAD naca0012.dat",
        "PPAR", "N %d" % panels, "", "",
        "PANE",
        "PSAV nodes.txt",
        "OPER",                       # inviscid: no VISC; Mach 0 is the default
        "PACC", "polar.txt", "",      # polar file, no dump file
        "ALFA %g" % ALPHAS[0],
        "CPWR cp.txt",
        "ALFA %g" % ALPHAS[1],
        "PACC", "", "QUIT", ""])
    env = dict(os.environ, LD_PRELOAD=shim)
    try:
        p = subprocess.run(["xfoil"], input=cmd, text=True, cwd=tmp, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120)
    except subprocess.TimeoutExpired:
        die("xfoil did not finish within 120 s")
    if p.returncode != 0:
        die("xfoil failed (exit %d):\n%s" % (p.returncode, p.stdout[-2000:]))
    m = re.search(r"XFOIL\s+Version\s+(\S+)", p.stdout)
    version = m.group(1) if m else "unknown"
    found = re.findall(r"Number of panel nodes\s+(\d+)", p.stdout)   # the last: PANE's
    used = int(found[-1]) if found else None
    tail = p.stdout[-2000:]
    if not os.path.exists(os.path.join(tmp, "cp.txt")):
        die("xfoil wrote no Cp file:\n" + tail)
    names, cp_rows = read_table(os.path.join(tmp, "cp.txt"), "Cp")
    _, nodes = read_table(os.path.join(tmp, "nodes.txt"), "panel node")
    _, polar = read_table(os.path.join(tmp, "polar.txt"), "polar")
    return version, used, names, cp_rows, nodes, polar


def split_sides(names, cp_rows, nodes):
    """(upper, lower) lists of (x, cp), each from LE to TE."""
    low = [n.lower() for n in names] if names else []
    if "x" in low and "cp" in low:
        ix, icp = low.index("x"), low.index("cp")
        iy = low.index("y") if "y" in low else None
    elif cp_rows and len(cp_rows[0]) == 3:
        ix, iy, icp = 0, 1, 2
    else:
        ix, iy, icp = 0, None, 1
    xs = [r[ix] for r in cp_rows]
    cps = [r[icp] for r in cp_rows]
    if iy is not None:
        ys = [r[iy] for r in cp_rows]
    else:
        if len(nodes) != len(cp_rows):
            die("PSAV wrote %d nodes, CPWR %d rows" % (len(nodes), len(cp_rows)))
        for (xn, _), x in zip(nodes, xs):
            if abs(xn - x) > 1e-5:
                die("PSAV and CPWR nodes differ (x %.6f vs %.5f)" % (xn, x))
        ys = [r[1] for r in nodes]
        xs_fine = [r[0] for r in nodes]
    ile = min(range(len(xs)), key=lambda i: (xs_fine if iy is None else xs)[i])
    upper = [(xs[i], cps[i]) for i in range(ile)]
    lower = [(xs[i], cps[i]) for i in range(ile + 1, len(xs))]
    if ys[ile] >= 0.0:
        upper.append((xs[ile], cps[ile]))
    if ys[ile] <= 0.0:
        lower.insert(0, (xs[ile], cps[ile]))
    if any(ys[i] < 0.0 for i in range(ile)) or any(ys[i] > 0.0 for i in range(ile + 1, len(ys))):
        die("xfoil's node sequence is not upper TE -> LE -> lower TE")
    upper.reverse()
    return upper, lower


def interp(side, x):
    for (x0, c0), (x1, c1) in zip(side, side[1:]):
        if x0 <= x <= x1:
            return c0 if x1 == x0 else c0 + (c1 - c0) * (x - x0) / (x1 - x0)
    return side[0][1] if x < side[0][0] else side[-1][1]


def side_difference(upper, lower):
    if len(upper) == len(lower) and all(abs(u[0] - l[0]) <= 1e-5 for u, l in zip(upper, lower)):
        return max(abs(u[1] - l[1]) for u, l in zip(upper, lower)), "mirror nodes"
    return max(abs(c - interp(lower, x)) for x, c in upper), "linear interpolation in x"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--panels", type=int, default=240, help="XFOIL panel nodes (PPAR N)")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", "tests", "data",
                                                  "naca0012_cp_inviscid.csv"))
    a = ap.parse_args()
    if shutil.which("xfoil") is None:
        die("xfoil not found: apt-get install xfoil")
    with tempfile.TemporaryDirectory() as tmp:
        shim = fpe_shim(tmp)
        npts = write_coordinates(os.path.join(tmp, "naca0012.dat"))
        version, used, names, cp_rows, nodes, polar = run_xfoil(tmp, shim, a.panels)
    if used is not None and used != a.panels:
        die("xfoil used %d panel nodes, not %d" % (used, a.panels))
    cl = {}
    for r in polar:
        if len(r) >= 2:
            cl[round(r[0], 3)] = r[1]
    if any(round(al, 3) not in cl for al in ALPHAS):
        die("xfoil's polar lacks alpha %s (has %s)" % (ALPHAS, sorted(cl)))
    cl0, cl2 = cl[0.0] + 0.0, cl[2.0]
    slope = cl2 / math.radians(2.0)
    upper, lower = split_sides(names, cp_rows, nodes)
    dmax, how = side_difference(upper, lower)
    xmin, cpmin = min(upper + lower, key=lambda r: r[1])
    xle, cple = upper[0] if upper[0][1] >= lower[0][1] else lower[0]
    out = os.path.abspath(a.out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        f.write("# NACA 0012, inviscid pressure coefficient at alpha = 0 deg, Mach 0 (XFOIL panel method).\n")
        f.write("# Generated by: scripts/make_naca0012_cp.py --panels %d\n" % a.panels)
        f.write("# XFOIL %s (Debian), inviscid (no VISC), Mach 0, alpha = 0 deg; Cp = 1 - (q/V_inf)^2.\n" % version)
        f.write("# Geometry: aero/include/swirl/aero/airfoil.hpp NACA 0012, closed trailing edge, uncambered:\n")
        f.write("#   z = +-z_t(x), z_t = 5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - 0.1036 x^4),\n")
        f.write("#   t = 0.12; %d points (Selig order, cosine spacing, %d per side), LOAD, then PPAR N %d and\n"
                % (npts, N_SIDE + 1, a.panels))
        f.write("#   PANE: %d panel nodes (XFOIL defaults otherwise). x_over_c: XFOIL's panel nodes as CPWR\n" % a.panels)
        f.write("#   writes them (5 decimals).\n")
        f.write("# cl (XFOIL, inviscid): %.4f at 0 deg, %.4f at 2 deg; lift slope cl(2 deg)/(2 deg in rad) = %.3f /rad.\n"
                % (cl0, cl2, slope))
        f.write("# Upper/lower symmetry check: max |cp_upper - cp_lower| = %.5f (%s%s); not symmetrised.\n"
                % (dmax, how, ", identical to XFOIL's 5 decimals" if dmax == 0.0 else ""))
        f.write("# Min cp %.5f at x/c %.5f; cp at the node nearest the LE stagnation point %.5f (x/c %.5f).\n"
                % (cpmin, xmin, cple, xle))
        f.write("# Rows: side 'upper' from LE to TE, then 'lower' from LE to TE.\n")
        f.write("x_over_c,side,cp\n")
        for name, rows in (("upper", upper), ("lower", lower)):
            for x, c in rows:
                f.write("%.5f,%s,%.5f\n" % (x + 0.0, name, c + 0.0))
    print("wrote %s (%d + %d rows; cl(0) %.4f, cl(2) %.4f, slope %.3f/rad; min cp %.4f at x/c %.4f;"
          " max |upper - lower| %.5f)" % (out, len(upper), len(lower), cl0, cl2, slope, cpmin, xmin, dmax))


if __name__ == "__main__":
    main()
