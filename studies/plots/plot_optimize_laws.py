#!/usr/bin/python3
"""Pareto fronts of several `varp optimize` runs of the same problem, one per control law, overlaid.

  plot_optimize_laws.py DIR [DIR ...] --png-out PNG_DIR
      Each DIR (written by `varp optimize --out DIR --pareto K`) holds config.ini (its
      controller.law names the curve), history.csv, pareto.csv, summary.json and, if present,
      validation.csv. Writes PNG_DIR/pareto_laws.png:
        left   aggregated time against aggregated effort of each run: its Pareto points, start and
               best point, and the paper's law's settling floor (summary.json settling_floor);
        right  the same two numbers on the held-out flights (validation.csv), start -> best.
      The runs should share the objective, the constraints, the scenario set, the budget and the
      seed; the figure compares whatever it is given.
"""
import argparse
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402
from plot_common import InputError, np, plt  # noqa: E402

PROG = "plot_optimize_laws.py"
COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown"]


def load_run(d):
    pc.require_dir(d)
    ini_path = os.path.join(d, "config.ini")
    pc.require_file(ini_path)
    law = pc.ini_get(pc.load_ini(ini_path), ini_path, "controller", "law", "double-varp")
    h = pc.load_csv(os.path.join(d, "history.csv"), ["eval", "time", "effort", "feasible"], text=["phase"])
    path = os.path.join(d, "pareto.csv")
    p = pc.load_csv(path, ["time", "effort"], min_rows=0) if os.path.isfile(path) else None
    s = pc.load_json(os.path.join(d, "summary.json"))
    v = None
    path = os.path.join(d, "validation.csv")
    if os.path.isfile(path):
        v = pc.load_csv(path, ["time", "effort"], text=["gains"])
    return {"dir": d, "law": law, "history": h, "pareto": p, "summary": s, "validation": v}


def plot_fronts(ax, runs):
    floor = None
    for n, r in enumerate(runs):
        c = COLORS[n % len(COLORS)]
        h, p, s = r["history"], r["pareto"], r["summary"]
        if p is not None and len(p["time"]):
            o = np.argsort(p["effort"])
            ax.plot(p["effort"][o], p["time"][o], "o-", color=c, label="%s: Pareto points" % r["law"])
        ax.plot([h["effort"][0]], [h["time"][0]], "s", color=c, mec="black", ms=8)
        b = int(s.get("best_eval", 1)) - 1
        if 0 <= b < len(h["time"]):
            ax.plot([h["effort"][b]], [h["time"][b]], "*", color=c, mec="black", ms=14)
        floor = floor or (s.get("settling_floor") or {}).get("time_term_floor_s")
    if floor is not None:
        ax.axhline(floor, color="black", ls="--", lw=1, label="settling floor of double-varp (%.3g s)" % floor)
    ax.plot([], [], "s", color="white", mec="black", label="start (defaults)")
    ax.plot([], [], "*", color="white", mec="black", ms=12, label="best point")
    ax.set_xscale("log")
    ax.set_xlabel("aggregated integrated effort E (rad/s)")
    ax.set_ylabel("aggregated time measure T (s)")
    ax.set_title("the search's flights")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def plot_held_out(ax, runs):
    for n, r in enumerate(runs):
        v = r["validation"]
        if v is None:
            continue
        c = COLORS[n % len(COLORS)]
        g = np.array(v["gains"])
        pts = [(np.mean(v["effort"][g == k]), np.mean(v["time"][g == k])) for k in ("start", "best")]
        ax.annotate("", xy=pts[1], xytext=pts[0], arrowprops=dict(arrowstyle="->", color=c, lw=1.5))
        ax.plot(*pts[0], "s", color=c, mec="black", ms=8)
        ax.plot(*pts[1], "*", color=c, mec="black", ms=14, label="%s (%d flights)" % (r["law"], (g == "best").sum()))
    ax.set_xscale("log")
    ax.set_xlabel("mean integrated effort E (rad/s)")
    ax.set_ylabel("mean time measure T (s)")
    ax.set_title("held-out random flights: start -> best")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.strip(), epilog=pc.EXIT_STATUS,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", metavar="DIR", nargs="+", help="varp optimize output directories")
    ap.add_argument("--png-out", "--out", dest="png_out", metavar="PNG_DIR", required=True,
                    help="directory for pareto_laws.png (created if missing)")
    a = ap.parse_args()
    runs = [load_run(d) for d in a.dirs]
    if len({r["law"] for r in runs}) != len(runs):
        raise InputError("two of the directories optimise the same law: %s" % ", ".join(r["law"] for r in runs))
    os.makedirs(a.png_out, exist_ok=True)
    pc.apply_style()
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.5))
    plot_fronts(axes[0], runs)
    plot_held_out(axes[1], runs)
    fig.suptitle("Every law on the same objective: settling time against effort (Pareto fronts, --pareto)")
    pc.report_written([pc.save_png(fig, os.path.join(a.png_out, "pareto_laws.png"))])
    return 0


if __name__ == "__main__":
    pc.run_main(PROG, main)
