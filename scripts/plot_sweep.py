#!/usr/bin/env python3
"""v-g and v-f plots of a flutter analysis.

    scripts/plot_sweep.py OUT_DIR [--pk PK.csv] [--sweep SWEEP.csv] [-o PREFIX]

Reads OUT_DIR/pk.csv (frequency-domain p-k: every tracked mode) and OUT_DIR/sweep.csv
(time-domain sweep: matrix-pencil modes per speed, the critical one flagged) where they exist,
and draws both on the same axes: damping ratio versus speed (v-g) and frequency versus speed
(v-f). p-k modes are lines, time-domain points are markers, the critical mode is highlighted and
the flutter speed (pk.json / flutter.json) marked. Writes PREFIX_vg.png and PREFIX_vf.png
(default OUT_DIR/flutter).

Runs under any python3: if matplotlib is missing it re-runs itself with /usr/bin/python3
(Debian's python3-matplotlib).
"""
import csv
import json
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    if os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3") and os.path.exists("/usr/bin/python3"):
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    sys.exit("plot_sweep.py: matplotlib is not installed (Debian: python3-matplotlib)")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def main(argv):
    args = argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if args else 2
    out = args[0]
    pk_path = os.path.join(out, "pk.csv")
    sweep_path = os.path.join(out, "sweep.csv")
    prefix = os.path.join(out, "flutter")
    i = 1
    while i < len(args):
        if args[i] in ("--pk", "--sweep", "-o") and i + 1 >= len(args):
            sys.exit(f"plot_sweep.py: {args[i]} needs a value (see --help)")
        if args[i] == "--pk":
            pk_path = args[i + 1]
        elif args[i] == "--sweep":
            sweep_path = args[i + 1]
        elif args[i] == "-o":
            prefix = args[i + 1]
        else:
            sys.exit(f"plot_sweep.py: unknown argument {args[i]}")
        i += 2
    have_pk, have_sweep = os.path.exists(pk_path), os.path.exists(sweep_path)
    if not have_pk and not have_sweep:
        sys.exit(f"plot_sweep.py: neither {pk_path} nor {sweep_path} exists")

    fig_g, ax_g = plt.subplots(figsize=(7, 4.5))
    fig_f, ax_f = plt.subplots(figsize=(7, 4.5))
    flutter = None
    if have_pk:
        rows = read_csv(pk_path)
        pk_json = read_json(os.path.join(os.path.dirname(pk_path), "pk.json"))
        crit = pk_json.get("flutter_mode") if pk_json else None
        modes = {}
        for r in rows:
            modes.setdefault(int(r["mode"]), []).append(r)
        for m, rs in sorted(modes.items()):
            v = [float(r["speed_mps"]) for r in rs]
            g = [100 * float(r["damping_ratio"]) for r in rs]
            f = [float(r["frequency_hz"]) for r in rs]
            label = f"p-k mode {m}: {rs[0]['description']}"
            width, alpha = (2.5, 1.0) if m == crit else (1.0, 0.6)
            ax_g.plot(v, g, lw=width, alpha=alpha, label=label)
            ax_f.plot(v, f, lw=width, alpha=alpha, label=label)
        if pk_json and pk_json.get("flutter_speed_mps") is not None:
            flutter = ("p-k", pk_json["flutter_speed_mps"], pk_json["flutter_frequency_hz"])
    diverging = []  # speeds whose critical root is a growing real pole (0 Hz, damping -100 %)
    if have_sweep:
        rows = read_csv(sweep_path)
        real = [r for r in rows if int(r.get("critical", 0)) == 1 and float(r["frequency_hz"]) == 0.0
                and float(r["damping_ratio"]) <= -0.999]
        diverging = [float(r["speed_mps"]) for r in real]
        rows = [r for r in rows if r not in real]
        # the rotors' forced harmonics (blade passage), never critical: drawn apart
        harm = [r for r in rows if int(float(r.get("rotor_harmonic", 0) or 0)) == 1]
        rows = [r for r in rows if r not in harm]
        if harm:
            hv = [float(r["speed_mps"]) for r in harm]
            ax_g.scatter(hv, [100 * float(r["damping_ratio"]) for r in harm], marker="+", s=30, color="0.7",
                         label="time domain, rotor harmonic (forced, never critical)")
            ax_f.scatter(hv, [float(r["frequency_hz"]) for r in harm], marker="+", s=30, color="0.7",
                         label="time domain, rotor harmonic (forced, never critical)")
        for critical in (0, 1):
            sel = [r for r in rows if int(r.get("critical", 0)) == critical]
            if not sel:
                continue
            v = [float(r["speed_mps"]) for r in sel]
            style = dict(marker="o", s=60, color="k", zorder=5) if critical else dict(marker="x", s=25, color="0.4")
            label = "time domain, critical mode" if critical else "time domain, other modes"
            ax_g.scatter(v, [100 * float(r["damping_ratio"]) for r in sel], label=label, **style)
            ax_f.scatter(v, [float(r["frequency_hz"]) for r in sel], label=label, **style)
        fl = read_json(os.path.join(os.path.dirname(sweep_path), "flutter.json"))
        if fl and fl.get("flutter_speed_mps") is not None:
            ax_g.axvline(fl["flutter_speed_mps"], color="k", ls=":", lw=1)
        if fl and fl.get("divergence_speed_mps") is not None:
            ax_g.axvline(fl["divergence_speed_mps"], color="b", ls="-.", lw=1)
            ax_g.annotate(f"time-domain divergence {fl['divergence_speed_mps']:.1f} m/s", (fl["divergence_speed_mps"], 0),
                          textcoords="offset points", xytext=(5, -15), color="b")
    if flutter:
        ax_g.axvline(flutter[1], color="r", ls="--", lw=1)
        ax_g.annotate(f"p-k flutter {flutter[1]:.1f} m/s, {flutter[2]:.2f} Hz", (flutter[1], 0),
                      textcoords="offset points", xytext=(5, 10), color="r")
    ax_g.axhline(0, color="k", lw=0.8)
    # overdamped and aperiodic roots sit at +-100 %: keep the axis on the oscillatory ones
    lo, hi = ax_g.get_ylim()
    lo, hi = max(lo, -25.0), min(hi, 25.0)
    ax_g.set_ylim(lo, hi)
    if diverging:  # off the axis: marked at its lower edge
        ax_g.scatter(diverging, [lo] * len(diverging), marker="v", s=70, color="b", zorder=6, clip_on=False,
                     label="time domain, diverging (growing real pole, damping -100 %)")
        ax_f.scatter(diverging, [0.0] * len(diverging), marker="v", s=70, color="b", zorder=6,
                     label="time domain, diverging (0 Hz)")
    ax_g.set_xlabel("speed (m/s)")
    ax_g.set_ylabel("damping ratio (%)")
    ax_f.set_xlabel("speed (m/s)")
    ax_f.set_ylabel("frequency (Hz)")
    for ax, title in ((ax_g, "v-g"), (ax_f, "v-f")):
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig_g.tight_layout()
    fig_f.tight_layout()
    fig_g.savefig(prefix + "_vg.png", dpi=120)
    fig_f.savefig(prefix + "_vf.png", dpi=120)
    print(f"wrote {prefix}_vg.png and {prefix}_vf.png")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
