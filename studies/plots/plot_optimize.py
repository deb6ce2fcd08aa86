#!/usr/bin/python3
"""Figures of a `varp optimize` output directory.

  plot_optimize.py DIR [--png-out PNG_DIR]
      DIR (written by `varp optimize --out DIR`) holds history.csv (pareto.csv, summary.json and
      validation.csv used when present). Writes into PNG_DIR (default DIR/figures):
        history.png     objective of every evaluation (feasible / infeasible) and the best
                        feasible objective so far, against the evaluation number, phases shaded;
        pareto.png      the Pareto front (aggregated time against aggregated effort) of
                        pareto.csv, with the start and best points (only if pareto.csv exists);
        validation.png  start against best gains on the held-out flights: time and effort per
                        flight (only if validation.csv exists);
        floor.png       each flight of the set at the best point against its settling floor (the
                        paper's law: only if summary.json has settling_floor). pareto.png draws
                        the floor of the time term too.
"""
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402
from plot_common import np, plt  # noqa: E402

PROG = "plot_optimize.py"


def plot_history(d, od):
    path = os.path.join(d, "history.csv")
    h = pc.load_csv(path, ["eval", "objective", "feasible", "best_objective", "time", "effort"],
                    text=["phase"])
    fig, ax = plt.subplots(figsize=(9, 5))
    ev = h["eval"]
    feas = h["feasible"] > 0.5
    obj = h["objective"]
    # Shade the phases.
    phases = h["phase"]
    start = 0
    colors = {"start": "#dddddd", "global": "#e8f0ff", "local": "#e8ffe8", "search": "#e8f0ff"}
    for i in range(1, len(phases) + 1):
        if i == len(phases) or phases[i] != phases[start]:
            name = phases[start]
            c = colors.get(name, "#fff3e0")
            ax.axvspan(ev[start] - 0.5, ev[i - 1] + 0.5, color=c, lw=0)
            if i - start > max(3, len(phases) // 30):
                ax.text(0.5 * (ev[start] + ev[i - 1]), 1.0, name, transform=ax.get_xaxis_transform(),
                        ha="center", va="bottom", fontsize=8)
            start = i
    ax.semilogy(ev[feas], obj[feas], ".", ms=4, color="tab:blue", label="feasible evaluation")
    if (~feas).any():
        ax.semilogy(ev[~feas], obj[~feas], "x", ms=4, color="tab:red", label="infeasible evaluation")
    best = h["best_objective"]
    ax.semilogy(ev, best, "-", color="black", lw=1.5, label="best feasible so far")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective  w_t T + w_e E  (s)")
    ax.set_title("varp optimize: objective history (%d evaluations)" % len(ev), pad=14)
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    return pc.save_png(fig, os.path.join(od, "history.png"))


def plot_pareto(d, od):
    path = os.path.join(d, "pareto.csv")
    if not os.path.isfile(path):
        return None
    p = pc.load_csv(path, ["level", "effort_bound", "time", "effort"], min_rows=0)
    h = pc.load_csv(os.path.join(d, "history.csv"), ["eval", "objective", "feasible", "time", "effort"],
                    text=["phase"])
    s = pc.load_json(os.path.join(d, "summary.json"))
    fig, ax = plt.subplots(figsize=(9, 5.5))
    main = np.array([not ph.startswith("pareto") for ph in h["phase"]])
    feas = h["feasible"] > 0.5
    ax.plot(h["effort"][main & feas], h["time"][main & feas], ".", color="#bbbbbb", ms=3,
            label="feasible evaluations of the search")
    if len(p["time"]):
        order = np.argsort(p["effort"])
        ax.plot(p["effort"][order], p["time"][order], "o-", color="tab:blue", label="Pareto points (pareto.csv)")
    ax.plot([h["effort"][0]], [h["time"][0]], "s", color="tab:red", ms=8, label="start")
    best = int(s.get("best_eval", 1)) - 1
    if 0 <= best < len(h["time"]):
        ax.plot([h["effort"][best]], [h["time"][best]], "*", color="black", ms=12, label="best (objective)")
    floor = (s.get("settling_floor") or {}).get("time_term_floor_s")
    if floor is not None:
        ax.axhline(floor, color="tab:green", ls="--", lw=1.2,
                   label="settling floor %.3g s (drag-limited; linear estimate)" % floor)
        ax.axhline((1.0 - s["settling_floor"]["margin"]) * floor, color="tab:green", ls=":", lw=1,
                   label="floor minus its margin")
    ax.set_xlabel("aggregated integrated effort E (rad/s)")
    ax.set_ylabel("aggregated time measure T (s)")
    ax.set_title("Pareto front: time against effort (epsilon-constraint)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    # Keep the axes on the interesting region: clip the penalised outliers.
    t = h["time"][main & feas]
    e = h["effort"][main & feas]
    if len(t) > 5:
        lo = min(t.min(), p["time"].min() if len(p["time"]) else t.min())
        if floor is not None:
            lo = min(lo, (1.0 - s["settling_floor"]["margin"]) * floor)
        ax.set_ylim(0.9 * lo, min(np.quantile(t, 0.9), 3.0 * t.min()) * 1.1)
    pos = e[e > 0]
    if len(pos):
        ax.set_xscale("log")  # efforts span decades between gentle and aggressive gains
        hi = max(np.quantile(pos, 0.95), p["effort"].max() if len(p["effort"]) else 0.0, h["effort"][0])
        ax.set_xlim(0.7 * min(pos.min(), p["effort"].min() if len(p["effort"]) else pos.min()), 1.5 * hi)
    return pc.save_png(fig, os.path.join(od, "pareto.png"))


def plot_validation(d, od):
    path = os.path.join(d, "validation.csv")
    if not os.path.isfile(path):
        return None
    v = pc.load_csv(path, ["time", "effort", "met_target"], text=["gains", "flight"])
    g = np.array(v["gains"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, col, label in ((axes[0], "time", "time measure T (s)"),
                           (axes[1], "effort", "integrated effort E (rad/s)")):
        s = v[col][g == "start"]
        b = v[col][g == "best"]
        lim = [0.0, 1.05 * max(np.nanmax(s), np.nanmax(b))]
        ax.plot(lim, lim, "--", color="gray", lw=1, label="equal")
        ax.plot(s, b, "o", ms=5, color="tab:blue", label="held-out flight")
        ax.set_xlim(lim)
        ax.set_ylim(lim)
        ax.set_xlabel("start gains: " + label)
        ax.set_ylabel("optimised gains: " + label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    n = int((g == "start").sum())
    fig.suptitle("Default (start) against optimised gains on %d held-out random flights" % n)
    return pc.save_png(fig, os.path.join(od, "validation.png"))


def plot_floor(d, od):
    """Each flight of the set at the best point against its settling floor (the paper's law only)."""
    s = pc.load_json(os.path.join(d, "summary.json"))
    if "settling_floor" not in s:
        return None
    b = pc.load_csv(os.path.join(d, "best_flights.csv"), ["time_to_target", "time", "settling_floor"],
                    text=["flight"])
    margin = s["settling_floor"]["margin"]
    names = b["flight"]
    y = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(9, max(4.5, 0.35 * len(names) + 2.0)))
    fig.subplots_adjust(left=0.24)
    fl = b["settling_floor"]
    ax.barh(y, fl, color="#cfe8cf", edgecolor="tab:green", label="settling floor ln(d0/tol)/|rate|")
    ax.plot((1.0 - margin) * fl, y, "|", color="tab:green", ms=14, mew=2, label="floor minus its margin")
    settled = np.isfinite(b["time_to_target"])
    ax.plot(b["time_to_target"][settled], y[settled], "o", color="black", label="best point: settling time")
    ax.plot(b["time"][~settled], y[~settled], "x", color="tab:red", label="best point: not settled (T penalty)")
    ax.set_yticks(y)
    ax.set_yticklabels(names, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("time (s)")
    ax.set_title("The optimised flights against the drag-limited settling floor of the paper's law")
    ax.grid(True, axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return pc.save_png(fig, os.path.join(od, "floor.png"))


def main():
    a = pc.figure_parser(PROG, __doc__, "a varp optimize output directory").parse_args()
    d, od = pc.require_dir(a.dir), pc.png_dir(a)
    pc.apply_style()
    wrote = [plot_history(d, od), plot_pareto(d, od), plot_validation(d, od), plot_floor(d, od)]
    pc.report_written([w for w in wrote if w])
    return 0


if __name__ == "__main__":
    pc.run_main(PROG, main)
