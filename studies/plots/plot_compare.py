#!/usr/bin/python3
"""Figures for the output of `varp compare`.

  plot_compare.py DIR [--png-out PNG_DIR]
      DIR holds compare.csv (config.ini optional, for the title). Writes into PNG_DIR (default
      DIR/figures):
        compare.png: per control law, the successes out of the flights, and the distributions over
            the flights of the time to target (s, settled flights), the peak control effort
            (rad/s^2, log scale), the maximum tilt (deg), the final distance (m, log scale) and the
            largest rotor saturation time (s); one dot per flight, the median as a bar;
        overlay_<scenario>.png for every DIR/flights/<scenario>/ written by
            `varp compare --trajectories`: the laws' trajectories overlaid (two 3D views, distance
            to the target and inclination against time; plot_flight.py --overlay).
"""

import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402
import plot_flight  # noqa: E402
from plot_common import InputError, np, plt  # noqa: E402

PROG = "plot_compare.py"
METRICS = [("time_to_target", "time to target (s)", "linear", True),
           ("peak_effort", r"peak control effort (rad/s$^2$)", "log", False),
           ("max_tilt_deg", r"maximum inclination $\theta$ (deg)", "linear", False),
           ("final_distance", "final distance (m)", "log", False),
           ("saturation_time", "largest rotor saturation time (s)", "linear", False)]


def _order(names):
    seen = []
    for n in names:
        if n not in seen:
            seen.append(n)
    return seen


def plot_table(d, out_dir):
    path = os.path.join(d, "compare.csv")
    tab = pc.load_csv(path, [m for m, _, _, _ in METRICS], text=["law", "flight", "status", "success"])
    laws = _order(tab["law"])
    succ = pc.truthy(tab["success"])
    colors = pc.scheme_colors(laws)
    law_arr = np.array(tab["law"])
    nflights = {l: int(np.sum(law_arr == l)) for l in laws}
    plant = ""
    cpath = os.path.join(d, "config.ini")
    if os.path.exists(cpath):
        ini = pc.load_ini(cpath)
        v = ini.get("vehicle", {})
        plant = "plant %s (band [%s, %s] rad/s, motor_tau %s s, rotor_spin %s)" % (
            ini.get("controller", {}).get("plant", "?"), v.get("w_min", "?"), v.get("w_max", "?"),
            v.get("motor_tau", "?"), v.get("rotor_spin", "?"))
    pc.apply_style()
    fig, axes = plt.subplots(2, 3, figsize=(18, 10.5))
    fig.subplots_adjust(left=0.06, right=0.98, top=0.88, bottom=0.12, wspace=0.25, hspace=0.42)
    x = np.arange(len(laws))
    rng = np.random.default_rng(0)  # deterministic jitter

    ax = axes[0][0]
    counts = [int(np.sum(succ[law_arr == l])) for l in laws]
    ax.bar(x, counts, color=[colors[l] for l in laws])
    for i, l in enumerate(laws):
        ax.text(i, counts[i], "%d/%d" % (counts[i], nflights[l]), ha="center", va="bottom", fontsize=10)
    ax.set_ylim(0, max(nflights.values()) * 1.15)
    ax.set_ylabel("successful flights")
    ax.set_title("success (status ok, settled on the final target)")
    ax.set_xticks(x)
    ax.set_xticklabels(laws, rotation=20, ha="right")

    for k, (m, label, scale, settled_only) in enumerate(METRICS):
        ax = axes[(k + 1) // 3][(k + 1) % 3]
        for i, l in enumerate(laws):
            sel = law_arr == l
            y = tab[m][sel]
            y = y[np.isfinite(y)]
            if scale == "log":
                y = y[y > 0]
            if y.size == 0:
                ax.text(i, 0.5, "none", ha="center", transform=ax.get_xaxis_transform(), color="gray")
                continue
            jit = rng.uniform(-0.18, 0.18, y.size)
            ax.scatter(i + jit, y, s=16, color=colors[l], alpha=0.8)
            med = float(np.median(y))
            ax.plot([i - 0.3, i + 0.3], [med, med], color="black", lw=2.2)
            ax.text(i + 0.32, med, "%.3g" % med, va="center", fontsize=9)
        if scale == "log":
            ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.set_xticks(x)
        ax.set_xticklabels(laws, rotation=20, ha="right")
        ax.set_xlim(-0.6, len(laws) - 0.2)
        ax.set_title(label.split(" (")[0] + (" (settled flights)" if settled_only else "") + "; bar: median")
    nf = max(nflights.values())
    fig.suptitle("Control laws compared over %d flights each\n%s" % (nf, plant), fontsize=13)
    return pc.save_png(fig, os.path.join(out_dir, "compare.png"))


def plot_overlays(d, out_dir):
    fdir = os.path.join(d, "flights")
    if not os.path.isdir(fdir):
        return []
    wrote = []
    for scen in sorted(os.listdir(fdir)):
        sd = os.path.join(fdir, scen)
        if not os.path.isdir(sd):
            continue
        laws = sorted(l for l in os.listdir(sd) if os.path.isfile(os.path.join(sd, l, "trajectory.csv")))
        if not laws:
            raise InputError("%s has no law subdirectory with a trajectory.csv" % sd)
        order = _order([l for l in pc.load_csv(os.path.join(d, "compare.csv"), [], text=["law"])["law"]
                        if l in laws]) or laws
        flights = [plot_flight.Flight(os.path.join(sd, l)) for l in order]
        wrote.append(plot_flight.plot_overlay(flights, order, os.path.join(out_dir, "overlay_%s.png" % scen)))
    return wrote


def main():
    a = pc.figure_parser(PROG, __doc__, "a varp compare output directory").parse_args()
    od = pc.png_dir(a)
    wrote = [plot_table(pc.require_dir(a.dir), od)] + plot_overlays(a.dir, od)
    pc.report_written(wrote)
    return 0


if __name__ == "__main__":
    pc.run_main(PROG, main)
