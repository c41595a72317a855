#!/usr/bin/env python3
"""Time histories of a run: tip heave and pitch, and pylon pitch and yaw when present (a propeller
with its hub held: its thrust and torque).

    scripts/plot_history.py RUN_DIR [-o FILE.png]

Reads RUN_DIR/history.csv and writes RUN_DIR/history.png (or FILE.png). Runs under any python3:
without matplotlib it re-runs itself with /usr/bin/python3 (Debian's python3-matplotlib).
"""
import csv
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    if os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3") and os.path.exists("/usr/bin/python3"):
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    sys.exit("plot_history.py: matplotlib is not installed (Debian: python3-matplotlib)")

PANELS = [("tip_heave_m", "tip heave (m)"), ("tip_pitch_rad", "tip pitch (rad)"),
          ("pylon_pitch_rad", "pylon pitch (rad)"), ("pylon_yaw_rad", "pylon yaw (rad)")]


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    run = argv[1]
    out = argv[3] if len(argv) > 3 and argv[2] == "-o" else os.path.join(run, "history.png")
    path = os.path.join(run, "history.csv")
    if not os.path.exists(path):
        sys.exit(f"plot_history.py: {path} does not exist")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_history.py: {path} has no rows")
    t = [float(r["time_s"]) for r in rows]
    panels = [(c, l) for c, l in PANELS if c in rows[0]]
    if not panels:
        # a propeller with its hub held (no tip, no pylon): its thrust and torque
        panels = [(c, c) for c in rows[0] if c.startswith(("thrust", "torque"))]
    if not panels:
        sys.exit(f"plot_history.py: {path} has none of the columns it plots "
                 f"({', '.join(c for c, _ in PANELS)}, thrust*, torque*)")
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True, squeeze=False)
    for ax, (c, label) in zip(axes[:, 0], panels):
        ax.plot(t, [float(r[c]) for r in rows], lw=1)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(os.path.basename(os.path.normpath(run)))
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
