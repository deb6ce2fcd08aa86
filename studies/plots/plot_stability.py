#!/usr/bin/python3
"""Figures for the output of `varp stability`.

  plot_stability.py DIR [--png-out PNG_DIR]
      DIR is a `varp stability --out DIR` directory (config.ini required). Draws a figure for each
      analysis whose output is there, into PNG_DIR (default DIR/figures):
        drag_sweep.csv (+ drag_crossing.json)  -> drag.png: spectral abscissa of the hover Jacobian
            against the isotropic drag gamma (kg/s), per controller variant, the zero line, the
            bisected crossing marked, the configured drag marked; full sweep and a zoom on the
            crossing;
        hover.json                              -> hover_eigenvalues.png: the hover eigenvalues in
            the complex plane (1/s), per variant;
        max_dt.csv                              -> max_dt.png: the largest stable step per scheme (s)
            with the bracket's unstable end and, if the file has it, the predicted_max_dt marker;
        gain_map.csv                            -> gain_map.png: time to target (s) over the two
            swept parameters, per variant; cells that do not settle marked by their outcome;
        basin.csv                               -> basin.png: time to target (s) over initial tilt
            (deg) x initial angular speed (rad/s), per variant and yaw; failures marked;
        floor.json + floor_grid.csv             -> floor.png: the paper's law's slowest hover mode
            over the planes (C1, mu) and (C2, l2), as a fraction of the drag floor -Gamma/(2M), and
            the base flight's settling time as a fraction of its floor, the margin line marked;
        rate.csv                                -> rate.png: the largest stable control period per
            variant and delay (s), bisected on flights, with the bracket's unstable end and the
            period where the sampled-data map at hover has spectral radius 1;
        traps.csv (+ traps_yaw.csv)             -> traps.png: the outcome (reached, trapped,
            collision, other) of the flight from each start of the grid, with the obstacles drawn
            to scale (the circle of each sphere's radius, dashed: the radius plus the body radius,
            which the centre of mass cannot enter) and the target; and the outcome against the
            initial yaw at the scenario's start.
      A directory with none of these files is an error.
"""

import csv
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402
from plot_common import InputError, np, plt  # noqa: E402

PROG = "plot_stability.py"
FAIL_COLORS = {"not settled": "#bdbdbd", "unrealizable": "#8c6bb1", "diverged": "#d62728",
               "undefined_state": "#7f2704", "integrator_failure": "#000000"}
STYLES = ["-", "--", "-.", ":"]
MARKERS = ["o", "s", "^", "v", "D"]


def _variants(names):
    seen = []
    for n in names:
        if n not in seen:
            seen.append(n)
    return seen


def _subtitle(d):
    ini_path = os.path.join(d, "config.ini")
    ini = pc.load_ini(ini_path)
    scen = ""
    try:
        with open(ini_path, encoding="utf-8") as f:
            for line in f:
                if line.startswith("# scenario:"):
                    scen = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    gains = ini.get("gains", {})
    g = ", ".join("%s = %s" % (k, gains[k]) for k in ("C1", "C2", "mu") if k in gains)
    drag = ini.get("vehicle", {}).get("drag", "?")
    return ini, ini_path, "scenario %s; %s; vehicle.drag %s kg/s" % (scen or "?", g, drag)


# -- drag sweep -----------------------------------------------------------------------------------
def plot_drag(d, out_dir, sub):
    path = os.path.join(d, "drag_sweep.csv")
    tab = pc.load_csv(path, ["gamma", "drag_x", "drag_y", "drag_z", "spectral_abscissa"],
                      text=["variant", "kind"], min_rows=2)
    cross = pc.load_json(os.path.join(d, "drag_crossing.json"), required=False) or {}
    crossings = {v.get("variant"): v for v in cross.get("variants", []) if isinstance(v, dict)}
    variants = _variants(tab["variant"])

    def crossing_of(v):
        c = crossings.get(v)
        return c["crossing"] if c and c.get("found") and c.get("crossing") is not None else None

    def legend_label(v):
        x = crossing_of(v)
        if x is not None:
            return "%s: crosses zero at gamma = %.4g kg/s" % (v, x)
        c = crossings.get(v)
        if c and c.get("note"):
            note = c["note"].replace("no crossing in the sweep: ", "no crossing, ").split(" (")[0]
            return "%s: %s" % (v, note if len(note) <= 80 else note[:77] + "...")
        return v

    rows = int(math.ceil((len(variants) + 3) / 2.0))  # legend rows (2 columns)
    height = 5.6 + 0.24 * rows
    pc.apply_style()
    fig, axes = plt.subplots(1, 2, figsize=(15, height))
    fig.subplots_adjust(left=0.07, right=0.98, top=1 - 1.0 / height, bottom=(1.0 + 0.24 * rows) / height,
                        wspace=0.22)
    colors = pc.scheme_colors(variants)
    conf_drag = None
    with_crossing = [v for v in variants if crossing_of(v) is not None]
    for j, ax in enumerate(axes):
        for k, v in enumerate(variants):
            idx = [i for i, (vv, kk) in enumerate(zip(tab["variant"], tab["kind"]))
                   if vv == v and kk == "isotropic"]
            if not idx:
                continue
            x = tab["gamma"][idx]
            y = tab["spectral_abscissa"][idx]
            o = np.argsort(x)
            ax.plot(x[o], y[o], linestyle=STYLES[k % 4], marker=MARKERS[k % 5], ms=4 + 2 * (k == 0),
                    mfc="none" if k else None, color=colors[v], label=legend_label(v) if j == 0 else None)
            for i, (vv, kk) in enumerate(zip(tab["variant"], tab["kind"])):
                if vv == v and kk == "configured":
                    conf_drag = (tab["drag_x"][i], tab["drag_y"][i], tab["drag_z"][i])
                    ax.plot([tab["drag_x"][i]], [tab["spectral_abscissa"][i]], marker="*", ms=15,
                            color=colors[v], mec="black", linestyle="none")
            x0 = crossing_of(v)
            if x0 is not None:
                ax.axvline(x0, color=colors[v], linestyle=":", lw=1.2)
                ax.plot([x0], [0.0], marker="X", ms=11, color=colors[v], mec="black", linestyle="none")
        ax.axhline(0.0, color="black", lw=1.0, linestyle="--")
        ax.set_xlabel(r"isotropic drag $\Gamma = \gamma I$: $\gamma$ (kg/s)")
        ax.set_ylabel(r"spectral abscissa $\max\ \mathrm{Re}\ \lambda$ (1/s)")
    axes[0].set_title("hover Jacobian over the whole sweep (isotropic drag)")
    if with_crossing:
        gmax = 4.0 * max(crossing_of(v) for v in with_crossing)
        axes[1].set_xlim(0.0, gmax)
        sel = np.array([(vv in with_crossing) for vv in tab["variant"]]) & (tab["gamma"] <= gmax) \
            & np.isfinite(tab["spectral_abscissa"])
        if np.any(sel):
            ys = tab["spectral_abscissa"][sel]
            pad = 0.1 * max(ys.max() - ys.min(), 1e-6)
            axes[1].set_ylim(min(ys.min(), 0.0) - pad, max(ys.max(), 0.0) + pad)
        axes[1].set_title("zoom on the zero crossing (bisected) of " + ", ".join(with_crossing), fontsize=10)
    else:
        axes[1].set_title("no zero crossing in the sweep (symmetric log scale)")
        axes[1].set_yscale("symlog", linthresh=1e-3)
    h, l = axes[0].get_legend_handles_labels()
    h += [plt.Line2D([], [], color="black", linestyle="--"),
          plt.Line2D([], [], marker="X", color="gray", mec="black", linestyle="none", ms=10),
          plt.Line2D([], [], marker="*", color="gray", mec="black", linestyle="none", ms=13)]
    l += ["zero: the stability boundary", "the bisected crossing",
          "at the configured drag diag(%g, %g, %g) kg/s" % conf_drag if conf_drag else "at the configured drag"]
    fig.legend(h, l, loc="lower center", ncol=2, frameon=False, bbox_to_anchor=(0.5, 0.0), fontsize=9)
    fig.suptitle("Hover stability against drag\n" + sub, fontsize=12)
    return pc.save_png(fig, os.path.join(out_dir, "drag.png"))


# -- hover eigenvalues ----------------------------------------------------------------------------
def plot_hover(d, out_dir, sub):
    path = os.path.join(d, "hover.json")
    h = pc.load_json(path)
    vs = h.get("variants") if isinstance(h, dict) else None
    if not vs:
        raise InputError("%s has no variants" % path)
    pc.apply_style()
    fig, ax = plt.subplots(figsize=(11, 6.5))
    fig.subplots_adjust(left=0.09, right=0.97, top=0.86, bottom=0.11)
    colors = pc.scheme_colors([v.get("name", "?") for v in vs])
    allre = []
    for k, v in enumerate(vs):
        ev = v.get("eigenvalues")
        if not isinstance(ev, list) or not ev:
            raise InputError("%s: variant %s has no eigenvalues" % (path, v.get("name")))
        try:
            re = np.array([float(e[0]) for e in ev])
            im = np.array([float(e[1]) for e in ev])
        except (TypeError, ValueError, IndexError):
            raise InputError("%s: eigenvalues of %s are not [re, im] pairs" % (path, v.get("name")))
        allre += list(re)
        ax.plot(re, im, linestyle="none", marker=MARKERS[k % 5], ms=9 - 3 * k if k < 2 else 5,
                mfc="none", mew=1.6, color=colors[v.get("name", "?")],
                label="%s: abscissa %.4g 1/s (%s)" % (
                    v.get("name"), v.get("spectral_abscissa", float("nan")),
                    "marginal" if v.get("marginal") else ("stable" if v.get("stable") else "unstable")))
    ax.axvline(0.0, color="black", lw=1.0, linestyle="--", label="imaginary axis")
    nz = [abs(x) for x in allre if x != 0]
    if nz and max(nz) / min(nz) > 100:
        lin = max(1e-4, min(nz))
        ax.set_xscale("symlog", linthresh=lin)
        ax.set_xlim(-1.5 * max(abs(min(allre)), lin), max(max(allre), 0.0) * 1.5 + lin)
        ax.set_xlabel(r"Re $\lambda$ (1/s, symmetric log scale, linear within $\pm$%.2g)" % lin)
    else:
        ax.set_xlabel(r"Re $\lambda$ (1/s)")
        lo = min(allre + [0.0])
        ax.set_xlim(1.1 * lo, max(max(allre), 0.0) + 0.1 * abs(lo) + 1e-9)
    ax.set_ylabel(r"Im $\lambda$ (rad/s)")
    ax.legend(loc="best")
    ax.set_title("Eigenvalues of the closed-loop Jacobian at hover (drag %s kg/s)\n%s"
                 % (h.get("drag", "?"), sub), fontsize=11)
    return pc.save_png(fig, os.path.join(out_dir, "hover_eigenvalues.png"))


def _is_number(text):
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


# -- largest stable step --------------------------------------------------------------------------
def plot_max_dt(d, out_dir, sub):
    path = os.path.join(d, "max_dt.csv")
    cols = ["scheme", "dt_stable", "dt_unstable"]
    tab = pc.load_csv(path, [], text=cols)
    # The linear prediction (predicted_max_dt) is marked where the file has it (older files do not).
    with open(path, newline="") as f:
        if "predicted_max_dt" in [h.strip() for h in next(csv.reader(f), [])]:
            tab = pc.load_csv(path, [], text=cols + ["predicted_max_dt"])
    # Schemes without a number (adaptive: "n/a (adaptive)") have no step limit: listed in the title.
    skipped = [sc for sc, v in zip(tab["scheme"], tab["dt_stable"]) if not _is_number(v)]
    keep = [i for i, v in enumerate(tab["dt_stable"]) if _is_number(v)]
    if not keep:
        raise InputError("%s: no scheme has a numeric dt_stable" % path)
    tab = {k: [v[i] for i in keep] for k, v in tab.items()}
    n = len(tab["scheme"])

    def num(cells):
        out = np.full(len(cells), np.nan)
        for i, c in enumerate(cells):
            try:
                out[i] = float(c)
            except ValueError:
                pass  # e.g. "n/a (adaptive)": shown as text
        return out
    pc.apply_style()
    hgt = 0.5 * n + 2.8
    fig, ax = plt.subplots(figsize=(11, hgt))
    fig.subplots_adjust(left=0.16, right=0.96, top=1 - 1.3 / hgt, bottom=1.3 / hgt)
    y = np.arange(n)
    st, un = num(tab["dt_stable"]), num(tab["dt_unstable"])
    ok = np.isfinite(st) & (st > 0)
    ax.barh(y[ok], st[ok], color="#4c72b0", label="largest stable step")
    uo = np.isfinite(un) & (un > 0)
    ax.plot(un[uo], y[uo], marker="|", ms=16, mew=2.2, color="#c44e52", linestyle="none",
            label="smallest unstable step (bracket end)")
    pr = num(tab.get("predicted_max_dt", [""] * n))
    po = np.isfinite(pr) & (pr > 0)
    if np.any(po):
        ax.plot(pr[po], y[po], marker="D", ms=8, mew=1.8, mfc="none", color="#55a868", linestyle="none",
                label="predicted: spectral radius of the step map at hover = 1")
    ax.set_xscale("log")
    if np.any(ok):
        ax.set_xlim(0.5 * np.nanmin(np.concatenate([st[ok], pr[po]])),
                    3.0 * np.nanmax(np.concatenate([st[ok], un[uo], pr[po]])))
    for i in range(n):
        if ok[i]:
            ax.text(st[i] * 1.04, y[i], "%.3g s" % st[i], va="center", fontsize=9)
        else:
            ax.text(ax.get_xlim()[0] * 1.1, y[i], tab["dt_stable"][i] or "none found",
                    va="center", fontsize=9, color="#c44e52")
    ax.set_yticks(y)
    ax.set_yticklabels(tab["scheme"])
    ax.invert_yaxis()
    ax.set_xlabel("step dt (s, log scale)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.75 / (hgt - 2.6)), ncol=3, frameon=False)
    note = ("\nnot shown (no fixed step): " + ", ".join(skipped)) if skipped else ""
    ax.set_title("Largest stable fixed step per scheme (bisected; criterion in max_dt.csv)\n" + sub + note,
                 fontsize=10)
    return pc.save_png(fig, os.path.join(out_dir, "max_dt.png"))


# -- largest stable control period ----------------------------------------------------------------
def plot_rate(d, out_dir, sub):
    path = os.path.join(d, "rate.csv")
    tab = pc.load_csv(path, [], text=["variant", "delay", "delay_s", "period_stable", "period_unstable",
                                      "predicted_period"])
    n = len(tab["variant"])
    if n == 0:
        raise InputError("%s: no rows" % path)

    def num(cells):
        return np.array([float(c) if _is_number(c) else np.nan for c in cells])
    labels = []
    for v, k, s in zip(tab["variant"], tab["delay"], tab["delay_s"]):
        labels.append("%s\n%s" % (v, {"none": "no delay", "one-period": "delay = T"}.get(k, "delay %s s" % s)))
    st, un, pr = num(tab["period_stable"]), num(tab["period_unstable"]), num(tab["predicted_period"])
    pc.apply_style()
    hgt = 0.6 * n + 2.8
    fig, ax = plt.subplots(figsize=(11, hgt))
    fig.subplots_adjust(left=0.22, right=0.96, top=1 - 1.3 / hgt, bottom=1.3 / hgt)
    y = np.arange(n)
    ok, uo, po = np.isfinite(st), np.isfinite(un), np.isfinite(pr)
    ax.barh(y[ok], st[ok], color="#4c72b0", label="largest stable period, flights")
    ax.plot(un[uo], y[uo], marker="|", ms=16, mew=2.2, color="#c44e52", linestyle="none",
            label="smallest unstable period")
    if np.any(po):
        ax.plot(pr[po], y[po], marker="D", ms=8, mew=1.8, mfc="none", color="#55a868", linestyle="none",
                label="predicted: sampled map at hover, rho = 1")
    top = np.nanmax(np.concatenate([st[ok], un[uo], pr[po], [0.0]]))
    ax.set_xlim(0.0, 1.6 * top if top > 0 else 1.0)
    for i in range(n):
        text = "%.4g s" % st[i] if ok[i] else "none found"
        if po[i] and ok[i]:
            text += "  (predicted / flights %.3f)" % (pr[i] / st[i])
        ax.text((st[i] if ok[i] else 0.0) + 0.01 * ax.get_xlim()[1], y[i] + 0.3, text, va="center", fontsize=9)
    ax.set_yticks(y)
    ax.set_yticklabels(labels, fontsize=9)
    ax.invert_yaxis()
    ax.set_xlabel("control period T = 1 / controller.rate (s), zero-order hold")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.75 / (hgt - 2.6)), ncol=3, frameon=False, fontsize=9)
    ax.set_title("Largest stable control period (bisected; criterion in rate.csv)\n" + sub, fontsize=10)
    return pc.save_png(fig, os.path.join(out_dir, "rate.png"))


# -- gain maps and basins -------------------------------------------------------------------------
def _outcome(status, ttt, realizable):
    if status != "ok":
        return status
    if not math.isfinite(ttt):
        return "not settled"
    if not realizable:
        return "unrealizable"
    return "ok"


def _grid_panel(ax, xs, ys, ttt, outcome, xlabel, ylabel, vmin, vmax, cmap, marker=None):
    """Cells over the index grid of the unique xs, ys; colour = time to target for outcome ok."""
    ux, uy = np.unique(xs), np.unique(ys)
    Z = np.full((len(uy), len(ux)), np.nan)
    for x, y, t, o in zip(xs, ys, ttt, outcome):
        i, j = np.searchsorted(uy, y), np.searchsorted(ux, x)
        if o == "ok":
            Z[i, j] = t
    im = ax.imshow(Z, origin="lower", aspect="auto", cmap=cmap, vmin=vmin, vmax=vmax,
                   extent=(-0.5, len(ux) - 0.5, -0.5, len(uy) - 0.5), interpolation="nearest")
    seen = set()
    for x, y, o in zip(xs, ys, outcome):
        if o == "ok":
            continue
        i, j = np.searchsorted(uy, y), np.searchsorted(ux, x)
        col = FAIL_COLORS.get(o, "#000000")
        ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, facecolor=col, edgecolor="white",
                                   hatch="xx" if o != "not settled" else None, lw=0.5,
                                   label=o if o not in seen else None))
        seen.add(o)
    ax.set_xticks(range(len(ux)))
    ax.set_xticklabels(["%.3g" % v for v in ux], rotation=45 if len(ux) > 6 else 0)
    ax.set_yticks(range(len(uy)))
    ax.set_yticklabels(["%.3g" % v for v in uy])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(False)
    if marker is not None:
        mx, my = marker
        fx = np.interp(mx, ux, np.arange(len(ux))) if ux[0] <= mx <= ux[-1] else None
        fy = np.interp(my, uy, np.arange(len(uy))) if uy[0] <= my <= uy[-1] else None
        if fx is not None and fy is not None:
            ax.plot([fx], [fy], marker="*", ms=16, color="white", mec="black", linestyle="none",
                    label="configured value")
    return im


def _figure_legend(fig, axes):
    """One legend at the bottom of the figure with the distinct entries of every panel."""
    seen = {}
    for ax in np.ravel(axes):
        for h, l in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(l, h)
    if seen:
        fig.legend(list(seen.values()), list(seen.keys()), loc="lower center", ncol=len(seen),
                   frameon=False, bbox_to_anchor=(0.5, 0.0))


def _panels(n):
    cols = min(n, 2)
    rows = int(math.ceil(n / cols))
    return rows, cols


def plot_gain_map(d, out_dir, sub, ini, ini_path):
    path = os.path.join(d, "gain_map.csv")
    pc.require_file(path)
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    if len(header) < 4 or header[:2] != ["law", "tau2_frame"]:
        raise InputError("%s: header must start law,tau2_frame,<x>,<y> (got %s)" % (path, ",".join(header)))
    px, py = header[2], header[3]
    tab = pc.load_csv(path, [px, py, "time_to_target"], text=["law", "tau2_frame", "status", "realizable"])
    real = pc.truthy(tab["realizable"])
    outcome = [_outcome(s, t, r) for s, t, r in zip(tab["status"], tab["time_to_target"], real)]
    keys = _variants(["%s/%s" % lf for lf in zip(tab["law"], tab["tau2_frame"])])
    docs = pc.ini_param_docs(ini_path)
    marker = None
    try:
        sx, kx = px.split(".", 1)
        sy, ky = py.split(".", 1)
        marker = (float(ini[sx][kx]), float(ini[sy][ky]))
    except (KeyError, ValueError):
        pass
    ok = np.array([o == "ok" for o in outcome])
    vmin = np.nanmin(tab["time_to_target"][ok]) if np.any(ok) else 0.0
    vmax = np.nanmax(tab["time_to_target"][ok]) if np.any(ok) else 1.0
    rows, cols = _panels(len(keys))
    pc.apply_style()
    fig, axes = plt.subplots(rows, cols, figsize=(7.5 * cols + 1.5, 5.8 * rows + 1.2), squeeze=False)
    fig.subplots_adjust(left=0.1, right=0.88, top=1 - 1.3 / (5.8 * rows + 1.2), bottom=0.2 if rows == 1 else 0.1,
                        wspace=0.3, hspace=0.45)
    im = None
    for n, key in enumerate(keys):
        ax = axes[n // cols][n % cols]
        idx = [i for i, k in enumerate("%s/%s" % lf for lf in zip(tab["law"], tab["tau2_frame"])) if k == key]
        cnt = sum(1 for i in idx if outcome[i] == "ok")
        im = _grid_panel(ax, tab[px][idx], tab[py][idx], tab["time_to_target"][idx],
                         [outcome[i] for i in idx], pc.param_label(docs, px), pc.param_label(docs, py),
                         vmin, vmax, "viridis", marker)
        ax.set_title("%s: %d of %d settle" % (key, cnt, len(idx)))
    for n in range(len(keys), rows * cols):
        axes[n // cols][n % cols].axis("off")
    _figure_legend(fig, axes)
    if im is not None:
        cax = fig.add_axes([0.9, 0.2, 0.015, 0.6])
        cax.grid(False)
        fig.colorbar(im, cax=cax, label="time to target (s)")
    fig.suptitle("Gain-space map: time to target, settled and realizable flights coloured\n" + sub, fontsize=11)
    return pc.save_png(fig, os.path.join(out_dir, "gain_map.png"))


def plot_basin(d, out_dir, sub):
    path = os.path.join(d, "basin.csv")
    tab = pc.load_csv(path, ["yaw_deg", "tilt_deg", "omega", "time_to_target"],
                      text=["law", "tau2_frame", "success", "status", "realizable"])
    real = pc.truthy(tab["realizable"])
    outcome = [_outcome(s, t, r) for s, t, r in zip(tab["status"], tab["time_to_target"], real)]
    succ = pc.truthy(tab["success"])
    outcome = ["ok" if s else (o if o != "ok" else "not settled") for s, o in zip(succ, outcome)]
    keys = _variants(["%s/%s, yaw %g deg" % t for t in zip(tab["law"], tab["tau2_frame"], tab["yaw_deg"])])
    labels = ["%s/%s, yaw %g deg" % t for t in zip(tab["law"], tab["tau2_frame"], tab["yaw_deg"])]
    ok = np.array([o == "ok" for o in outcome])
    vmin = np.nanmin(tab["time_to_target"][ok]) if np.any(ok) else 0.0
    vmax = np.nanmax(tab["time_to_target"][ok]) if np.any(ok) else 1.0
    rows, cols = _panels(len(keys))
    pc.apply_style()
    fig, axes = plt.subplots(rows, cols, figsize=(7.5 * cols + 1.5, 5.6 * rows + 1.2), squeeze=False)
    fig.subplots_adjust(left=0.08, right=0.88, top=1 - 1.3 / (5.6 * rows + 1.2), bottom=0.17 if rows == 1 else 0.1,
                        wspace=0.25, hspace=0.45)
    im = None
    for n, key in enumerate(keys):
        ax = axes[n // cols][n % cols]
        idx = [i for i, k in enumerate(labels) if k == key]
        cnt = sum(1 for i in idx if outcome[i] == "ok")
        im = _grid_panel(ax, tab["tilt_deg"][idx], tab["omega"][idx], tab["time_to_target"][idx],
                         [outcome[i] for i in idx], "initial tilt (deg)", "initial angular speed (rad/s)",
                         vmin, vmax, "viridis")
        ax.set_title("%s: %d of %d succeed" % (key, cnt, len(idx)))
    for n in range(len(keys), rows * cols):
        axes[n // cols][n % cols].axis("off")
    _figure_legend(fig, axes)
    if im is not None:
        cax = fig.add_axes([0.9, 0.2, 0.015, 0.6])
        cax.grid(False)
        fig.colorbar(im, cax=cax, label="time to target (s)")
    fig.suptitle("Basin of attraction: success (status ok, settled, realizable) coloured by time to target\n"
                 + sub, fontsize=11)
    return pc.save_png(fig, os.path.join(out_dir, "basin.png"))


# -- the settling floor ----------------------------------------------------------------------------
def _log_edges(v):
    """Cell edges of log-spaced centres v."""
    lv = np.log(v)
    mid = 0.5 * (lv[1:] + lv[:-1])
    return np.exp(np.concatenate([[2 * lv[0] - mid[0]], mid, [2 * lv[-1] - mid[-1]]]))


def _floor_panel(ax, xs, ys, z, vmin, vmax, cmap, xlabel, ylabel):
    ux, uy = np.unique(xs), np.unique(ys)
    Z = np.full((len(uy), len(ux)), np.nan)
    for x, y, v in zip(xs, ys, z):
        Z[np.searchsorted(uy, y), np.searchsorted(ux, x)] = v
    ax.set_facecolor("#bdbdbd")  # cells without a value: unstable, or not settled
    ax.grid(False)
    im = ax.pcolormesh(_log_edges(ux), _log_edges(uy), np.ma.masked_invalid(Z), cmap=cmap, vmin=vmin, vmax=vmax,
                       shading="flat")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(False)
    return im, ux, uy, Z


def plot_floor(d, out_dir, sub, ini, ini_path):
    info = pc.load_json(os.path.join(d, "floor.json"))
    path = os.path.join(d, "floor_grid.csv")
    tab = pc.load_csv(path, ["x", "y", "abscissa_x", "abscissa_z", "time_to_target"], text=["plane", "status"])
    planes = info["planes"]
    floor_x = info["drag_floor"][0]
    flight = info["flight"]
    floor_s, margin = flight["floor_s"], flight["margin"]
    docs = pc.ini_param_docs(ini_path)
    pc.apply_style()
    fig, axes = plt.subplots(2, len(planes), figsize=(7.2 * len(planes) + 1.0, 11.5), squeeze=False)
    fig.subplots_adjust(left=0.08, right=0.9, top=0.9, bottom=0.07, wspace=0.3, hspace=0.35)
    best = info["best_over_box"]["x"]
    for n, pl in enumerate(planes):
        idx = np.array([p == pl["name"] for p in tab["plane"]])
        xs, ys = tab["x"][idx], tab["y"][idx]
        ratio = tab["abscissa_x"][idx] / floor_x
        ratio = np.where(ratio > 0, ratio, np.nan)  # unstable or marginal: grey
        xl, yl = pc.param_label(docs, pl["x"]), pc.param_label(docs, pl["y"])
        ax = axes[0][n]
        im0, ux, uy, Z = _floor_panel(ax, xs, ys, ratio, 0.0, 1.0, "viridis", xl, yl)
        if np.isfinite(Z).any() and len(ux) > 2 and len(uy) > 2:
            cs = ax.contour(ux, uy, Z, levels=[0.5, 0.9, 0.99], colors="white", linewidths=0.8)
            ax.clabel(cs, fmt="%.2f", fontsize=7)
        ax.set_title("slowest horizontal mode / drag floor %.4g 1/s" % floor_x, fontsize=10)
        ttt = tab["time_to_target"][idx]
        ok = np.array([s == "ok" for s, i in zip(tab["status"], idx) if i]) & np.isfinite(ttt)
        ax = axes[1][n]
        im1, ux, uy, Z = _floor_panel(ax, xs, ys, np.where(ok, ttt / floor_s, np.nan), 1.0 - margin, 2.5,
                                      "magma_r", xl, yl)
        if np.isfinite(Z).any() and len(ux) > 2 and len(uy) > 2:
            cs = ax.contour(ux, uy, Z, levels=[1.0, 1.25, 1.5], colors="white", linewidths=0.8)
            ax.clabel(cs, fmt="%.2f", fontsize=7)
        ax.set_title("base flight: settling time / its floor %.3g s (grey: not settled)" % floor_s, fontsize=10)
        for row in (0, 1):
            a = axes[row][n]
            try:
                sx, kx = pl["x"].split(".", 1)
                sy, ky = pl["y"].split(".", 1)
                a.plot([float(ini[sx][kx])], [float(ini[sy][ky])], marker="*", ms=14, color="white",
                       mec="black", ls="none", label="configured gains")
            except (KeyError, ValueError):
                pass
            if pl["x"] == "gains.C1" and pl["y"] == "gains.mu":
                a.plot([best["C1"]], [best["mu"]], marker="X", ms=11, color="tab:red", mec="white", ls="none",
                       label="best over the box (%.4g x floor)" % best["ratio_to_drag_floor"])
    _figure_legend(fig, axes)
    for im, row, label in ((im0, 0, "slowest mode / drag floor (1 = at the floor)"),
                           (im1, 1, "settling time / floor (%.2f = the margin)" % (1.0 - margin))):
        pos = axes[row][-1].get_position()
        cax = fig.add_axes([0.92, pos.y0, 0.013, pos.height])
        cax.grid(False)
        fig.colorbar(im, cax=cax, label=label)
    fig.suptitle("The drag-limited settling floor of the paper's law (hover linearisation; the floor is a linear "
                 "estimate)\n" + sub, fontsize=11)
    return pc.save_png(fig, os.path.join(out_dir, "floor.png"))


# -- the trap map ----------------------------------------------------------------------------------
TRAP_COLORS = {"reached": "#2ca02c", "trapped": "#ff7f0e", "collision": "#d62728", "other": "#7f7f7f",
               "inside": "#ffffff"}
TRAP_ORDER = ["reached", "trapped", "collision", "other", "inside"]


def plot_traps(d, out_dir, sub, ini, ini_path):
    from matplotlib.patches import Circle, Patch
    path = os.path.join(d, "traps.csv")
    cols = ["x", "y", "z", "yaw_deg", "final_distance"]
    tab = pc.load_csv(path, cols, text=["outcome", "status"], min_rows=1)
    for o in tab["outcome"]:
        if o not in TRAP_COLORS:
            raise InputError("%s: unknown outcome %r" % (path, o))
    ypath = os.path.join(d, "traps_yaw.csv")
    ytab = pc.load_csv(ypath, cols, text=["outcome", "status"], min_rows=1) if os.path.exists(ypath) else None
    spheres = pc.parse_spheres(pc.ini_get(ini, ini_path, "obstacles", "spheres", ""), ini_path + " [obstacles] spheres")
    body = pc.ini_float(ini, ini_path, "vehicle", "body_radius", 0.0)
    start = pc.parse_vec(pc.ini_get(ini, ini_path, "init", "q", "0,0,0"), 3, ini_path + " [init] q")
    target = pc.parse_vec(pc.ini_get(ini, ini_path, "target", "q", "0,0,0"), 3, ini_path + " [target] q")
    xs, ys = np.unique(tab["x"]), np.unique(tab["y"])
    if len(xs) * len(ys) != len(tab["x"]):
        raise InputError("%s: the starts are not a full grid (%d x values, %d y values, %d rows)"
                         % (path, len(xs), len(ys), len(tab["x"])))
    pc.apply_style()
    ncol = 2 if ytab is not None else 1
    fig, axes = plt.subplots(1, ncol, figsize=(8.2 * ncol, 7.6), squeeze=False,
                             gridspec_kw={"width_ratios": [1.3, 1][:ncol]})
    fig.subplots_adjust(left=0.06, right=0.98, top=0.84, bottom=0.17, wspace=0.22)
    ax = axes[0][0]
    dx = (xs[1] - xs[0]) if len(xs) > 1 else 1.0
    dy = (ys[1] - ys[0]) if len(ys) > 1 else 1.0
    from matplotlib.patches import Rectangle
    for x, y, o in zip(tab["x"], tab["y"], tab["outcome"]):
        ax.add_patch(Rectangle((x - dx / 2, y - dy / 2), dx, dy, fc=TRAP_COLORS[o],
                               ec="#bdbdbd" if o == "inside" else "white", lw=0.6, alpha=0.85, zorder=1,
                               hatch="///" if o == "inside" else None))
    for c, r in spheres:
        ax.add_patch(Circle((c[0], c[1]), r, fc="#8c564b", ec="#5a3a2e", alpha=0.55, zorder=3))
        if body > 0:
            ax.add_patch(Circle((c[0], c[1]), r + body, fc="none", ec="#5a3a2e", ls="--", lw=1.0, zorder=3))
    ax.plot([start[0]], [start[1]], "o", mfc="none", mec="black", ms=11, mew=1.8, zorder=5)
    ax.annotate("S", (start[0], start[1]), xytext=(7, 7), textcoords="offset points", fontweight="bold")
    ax.plot([target[0]], [target[1]], "x", color="magenta", ms=12, mew=2.5, zorder=5)
    ax.annotate("T", (target[0], target[1]), xytext=(7, 7), textcoords="offset points", fontweight="bold",
                color="darkmagenta")
    lo = [min(xs.min() - dx / 2, target[0] - 0.3), min(ys.min() - dy / 2, target[1] - 0.3)]
    hi = [max(xs.max() + dx / 2, target[0] + 0.3), max(ys.max() + dy / 2, target[1] + 0.3)]
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("start x (m)")
    ax.set_ylabel("start y (m)")
    counts = {o: tab["outcome"].count(o) for o in TRAP_ORDER}
    ax.set_title("outcome by start (z = %g m, yaw 0): %s" % (
        tab["z"][0], ", ".join("%d %s" % (counts[o], o) for o in TRAP_ORDER if counts[o])))
    ax.grid(False)
    if ytab is not None:
        ax = axes[0][1]
        yaw = np.array(ytab["yaw_deg"])
        fd = np.array(ytab["final_distance"])
        for k, o in enumerate(ytab["outcome"]):
            ax.bar(yaw[k], 1, width=0.9 * (360.0 / len(yaw)), color=TRAP_COLORS[o], ec="white")
            ax.text(yaw[k], 1.02, "%.2g" % fd[k] if math.isfinite(fd[k]) else "", ha="center", va="bottom",
                    fontsize=8, rotation=90)
        ax.set_xlim(-180 - 180.0 / len(yaw), 180 - 180.0 / len(yaw))
        ax.set_ylim(0, 1.35)
        ax.set_yticks([])
        ax.set_xlabel("initial yaw (deg)")
        ax.set_title("outcome by initial yaw at S (labels: final distance, m)")
    names = {"other": "other (not settled by sim.tf, or failed)", "inside": "inside an obstacle (not flown)"}
    handles = [Patch(fc=TRAP_COLORS[o], ec="grey", hatch="///" if o == "inside" else None, label=names.get(o, o))
               for o in TRAP_ORDER]
    handles.append(Patch(fc="#8c564b", alpha=0.55, label="obstacle (true radius)"))
    if body > 0:
        handles.append(Patch(fc="none", ec="#5a3a2e", ls="--", label="radius + body radius %.2f m" % body))
    fig.legend(handles=handles, loc="lower center", ncol=4, frameon=False, bbox_to_anchor=(0.5, 0.01))
    fig.suptitle("Trap map: where the flight reaches the target, stalls in a local minimum of the field "
                 "(trapped) or collides\n" + sub, fontsize=11)
    return pc.save_png(fig, os.path.join(out_dir, "traps.png"))


def main():
    a = pc.figure_parser(PROG, __doc__, "a varp stability output directory").parse_args()
    d = pc.require_dir(a.dir)
    ini, ini_path, sub = _subtitle(d)
    od = pc.png_dir(a)
    wrote = []
    ex = lambda f: os.path.exists(os.path.join(d, f))  # noqa: E731
    if ex("drag_sweep.csv"):
        wrote.append(plot_drag(d, od, sub))
    if ex("hover.json"):
        wrote.append(plot_hover(d, od, sub))
    if ex("max_dt.csv"):
        wrote.append(plot_max_dt(d, od, sub))
    if ex("gain_map.csv"):
        wrote.append(plot_gain_map(d, od, sub, ini, ini_path))
    if ex("basin.csv"):
        wrote.append(plot_basin(d, od, sub))
    if ex("floor.json"):
        wrote.append(plot_floor(d, od, sub, ini, ini_path))
    if ex("rate.csv"):
        wrote.append(plot_rate(d, od, sub))
    if ex("traps.csv"):
        wrote.append(plot_traps(d, od, sub, ini, ini_path))
    if not wrote:
        raise InputError("%s has none of drag_sweep.csv, hover.json, max_dt.csv, gain_map.csv, basin.csv, floor.json, "
                         "rate.csv, traps.csv" % d)
    pc.report_written(wrote)
    return 0


if __name__ == "__main__":
    pc.run_main(PROG, main)
