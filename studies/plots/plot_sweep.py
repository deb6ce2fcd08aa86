#!/usr/bin/python3
"""Figures of a `varp sweep` parameter study.

  plot_sweep.py DIR [--png-out PNG_DIR]
      DIR holds sweep.csv (index, the swept parameters, status, the responses) and summary.json
      (the parameters and responses in order; config.ini used for the parameters' units when
      present). Writes into PNG_DIR (default DIR/figures):
        sweep.png      each headline response (time to target, peak and integrated effort, maximum
                       tilt, final distance, highest rotor speed; those the sweep recorded, else its
                       first six responses) against each swept parameter (at most four), one panel
                       per pair: flights with status ok as dots (joined in a one-parameter sweep),
                       the others as red crosses, a point whose response never happened (an empty
                       cell: the target never reached) as a grey triangle on the panel's floor;
        sweep_map.png  for a two-parameter grid (--method grid): the first headline response
                       with a value over the grid, points without one marked (only for that
                       design).
"""

import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402
from plot_common import InputError, np, plt  # noqa: E402

PROG = "plot_sweep.py"
HEADLINE = ["time_to_target", "peak_effort", "integrated_effort", "max_tilt_deg", "final_distance",
            "max_rotor_speed"]
UNITS = {"time_to_target": "s", "first_arrival": "s", "final_distance": "m", "max_tilt_deg": "deg",
         "peak_effort": "rad/s$^2$", "integrated_effort": "rad/s", "min_rotor_speed": "rad/s",
         "max_rotor_speed": "rad/s", "t_end": "s", "unrealizable_time": "s"}
MAX_PARAMS = 4
LOG_RESPONSES = ("final_distance", "peak_effort", "max_orthogonality_defect", "max_hdot_torque")


class Sweep:
    """sweep.csv and summary.json of one sweep."""

    def __init__(self, d):
        spath = os.path.join(d, "summary.json")
        summ = pc.load_json(spath)
        if not isinstance(summ, dict):
            raise InputError("%s: expected a JSON object" % spath)
        self.params = list(summ.get("parameters") or [])
        responses = list(summ.get("responses") or [])
        if not self.params:
            raise InputError("%s names no swept parameter (\"parameters\")" % spath)
        self.method = summ.get("method", "?")
        self.scenario = summ.get("scenario") or "default configuration"
        cpath = os.path.join(d, "sweep.csv")
        self.table = pc.load_csv(cpath, self.params + responses, text=["status"])
        self.chosen = [r for r in HEADLINE if r in responses] or responses[:6]
        if not self.chosen:
            raise InputError("%s names no response (\"responses\")" % spath)
        ini = os.path.join(d, "config.ini")
        self.docs = pc.ini_param_docs(ini) if os.path.isfile(ini) else {}
        self.ok = np.array([s == "ok" for s in self.table["status"]], dtype=bool)

    def param_label(self, p):
        return pc.param_label(self.docs, p).split("\n")[0]

    def title(self):
        return "varp sweep (%s, %d points) of %s" % (self.method, len(self.ok), self.scenario)


def response_label(r):
    return "%s (%s)" % (r, UNITS[r]) if r in UNITS else r


def use_log(r, y):
    pos = y[np.isfinite(y)]
    return r in LOG_RESPONSES and len(pos) > 0 and (pos > 0).all() and pos.max() > 20 * pos.min()


def panel(ax, sw, p, r, one_param):
    x, y = sw.table[p], sw.table[r]
    have = np.isfinite(y)
    good, bad = have & sw.ok, have & ~sw.ok
    if one_param and good.sum() > 1:
        order = np.argsort(x[good])
        ax.plot(x[good][order], y[good][order], "-", color="tab:blue", lw=1, alpha=0.6)
    ax.plot(x[good], y[good], "o", ms=4, color="tab:blue", label="status ok")
    if bad.any():
        ax.plot(x[bad], y[bad], "x", ms=6, color="tab:red", label="stopped early")
    if (~have).any():
        ax.plot(x[~have], np.zeros((~have).sum()) + 0.02, "v", ms=6, color="0.5",
                transform=ax.get_xaxis_transform(), clip_on=False, label="never (empty cell)")
    if use_log(r, y):
        ax.set_yscale("log")


def plot_panels(sw, out_dir):
    params = sw.params[:MAX_PARAMS]
    if len(sw.params) > MAX_PARAMS:
        pc.warn(PROG, "%d swept parameters; sweep.png shows the first %d" % (len(sw.params), MAX_PARAMS))
    nr, nc = len(sw.chosen), len(params)
    fig, axes = plt.subplots(nr, nc, figsize=(1.5 + 3.6 * nc, 0.8 + 2.5 * nr), squeeze=False,
                             sharex="col")
    for i, r in enumerate(sw.chosen):
        for j, p in enumerate(params):
            ax = axes[i][j]
            panel(ax, sw, p, r, len(sw.params) == 1)
            if j == 0:
                ax.set_ylabel(response_label(r), fontsize=9)
            if i == nr - 1:
                ax.set_xlabel(sw.param_label(p), fontsize=9)
    handles, labels = [], []
    for row in axes:
        for ax in row:
            for h, lab in zip(*ax.get_legend_handles_labels()):
                if lab not in labels:
                    handles.append(h)
                    labels.append(lab)
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), frameon=False)
    fig.suptitle(sw.title(), fontsize=12)
    fig.tight_layout(rect=(0, 0.04, 1, 0.96))
    return pc.save_png(fig, os.path.join(out_dir, "sweep.png"))


def edges(v):
    """Cell edges around sorted centres v (half-way between neighbours)."""
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def plot_map(sw, out_dir):
    """sweep_map.png for a two-parameter grid; None for any other design."""
    if sw.method != "grid" or len(sw.params) != 2:
        return None
    px, py = sw.params
    xs, ys = np.unique(sw.table[px]), np.unique(sw.table[py])
    if len(xs) * len(ys) != len(sw.ok):
        return None
    # The first headline response that has a value somewhere (time to target is empty when no
    # flight settles).
    r = next((c for c in sw.chosen if np.isfinite(sw.table[c]).any()), sw.chosen[0])
    z = np.full((len(ys), len(xs)), math.nan)
    for x, y, v in zip(sw.table[px], sw.table[py], sw.table[r]):
        z[np.searchsorted(ys, y), np.searchsorted(xs, x)] = v
    fig, ax = plt.subplots(figsize=(8, 6))
    ax.grid(False)  # before pcolormesh, which would otherwise remove it (deprecated)
    mesh = ax.pcolormesh(edges(xs), edges(ys), np.ma.masked_invalid(z), cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label=response_label(r))
    iy, ix = np.nonzero(~np.isfinite(z))
    if len(ix):
        ax.plot(xs[ix], ys[iy], "x", color="tab:red", ms=8, label="no value (%s never happened)" % r)
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel(sw.param_label(px))
    ax.set_ylabel(sw.param_label(py))
    ax.set_title(sw.title(), fontsize=11)
    return pc.save_png(fig, os.path.join(out_dir, "sweep_map.png"))


def main():
    a = pc.figure_parser(PROG, __doc__, "a varp sweep output directory").parse_args()
    sw = Sweep(pc.require_dir(a.dir))
    od = pc.png_dir(a)
    pc.apply_style()
    wrote = [plot_panels(sw, od), plot_map(sw, od)]
    pc.report_written([w for w in wrote if w])
    return 0


if __name__ == "__main__":
    pc.run_main(PROG, main)
