#!/usr/bin/python3
"""Convergence and work-precision figures for the output of `varp converge`.

  plot_converge.py DIR [--png-out PNG_DIR]
      DIR holds convergence.csv, orders.json and work_precision.csv (reference.json optional,
      for the title and the error floor). Writes convergence.png (error against dt for the
      fixed-step schemes, with reference slopes; error against tolerance for the adaptive ones)
      and work_precision.png (error against right-hand-side evaluations and against wall time,
      every scheme) into PNG_DIR (default DIR/figures).
"""

import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402
from plot_common import InputError, np, plt  # noqa: E402

PROG = "plot_converge.py"
ERR_LABEL = r"error at $t_f$: $\|\mathrm{Log}(R^T R_{ref})\| + \|x - x_{ref}\|$"


def _schemes_in_order(names):
    seen = []
    for n in names:
        if n not in seen:
            seen.append(n)
    return seen


class Study:
    def __init__(self, d):
        self.dir = d
        cpath = os.path.join(d, "convergence.csv")
        opath = os.path.join(d, "orders.json")
        wpath = os.path.join(d, "work_precision.csv")
        for p in (cpath, opath, wpath):
            pc.require_file(p)
        self.cv = pc.load_csv(cpath, ["h", "error", "rhs_evals"], text=["scheme", "kind", "status"])
        self.wp = pc.load_csv(wpath, ["h", "error", "rhs_evals", "wall_s_median"],
                              text=["scheme", "kind"])
        for path, tab in ((cpath, self.cv), (wpath, self.wp)):
            bad = sorted({k for k in tab["kind"] if k not in ("dt", "tol")})
            if bad:
                raise InputError("%s: column kind has %s (expected dt or tol)"
                                 % (path, ", ".join(repr(b) for b in bad)))
            if not np.all(np.isfinite(tab["h"]) & (tab["h"] > 0)):
                raise InputError("%s: column h must be positive and finite" % path)
        self.orders = pc.load_json(opath)
        if not isinstance(self.orders, dict):
            raise InputError("%s: expected a JSON object keyed by scheme" % opath)
        for k, v in self.orders.items():
            if not isinstance(v, dict):
                raise InputError("%s: entry %r is not an object" % (opath, k))
        self.ref = pc.load_json(os.path.join(d, "reference.json"), required=False) or {}
        if not isinstance(self.ref, dict):
            raise InputError("%s: expected a JSON object" % os.path.join(d, "reference.json"))
        self.schemes = _schemes_in_order(self.cv["scheme"] + self.wp["scheme"])
        self.colors = pc.scheme_colors(self.schemes)
        self.kind = {}
        for s, k in zip(self.cv["scheme"] + self.wp["scheme"], self.cv["kind"] + self.wp["kind"]):
            if self.kind.setdefault(s, k) != k:
                raise InputError("%s / %s: scheme %s has both kinds dt and tol"
                                 % (cpath, wpath, s))
        missing = [s for s in _schemes_in_order(self.cv["scheme"]) if s not in self.orders]
        if missing:
            pc.warn(PROG, "%s has no entry for %s; plotted without a fitted order"
                    % (opath, ", ".join(missing)))
        nfail = sum(1 for st in self.cv["status"] if st != "ok")
        if nfail:
            pc.warn(PROG, "%s: %d run(s) with status other than ok are not plotted" % (cpath, nfail))

    def rows(self, tab, scheme, ok_only=True):
        idx = [i for i, s in enumerate(tab["scheme"]) if s == scheme]
        if ok_only and "status" in tab:
            idx = [i for i in idx if tab["status"][i] == "ok"]
        idx = [i for i in idx if math.isfinite(tab["error"][i]) and tab["error"][i] > 0]
        return np.array(idx, dtype=int)

    def title(self):
        prob = self.ref.get("problem", "?")
        tf = self.ref.get("tf")
        s = "problem %s" % prob
        if isinstance(tf, (int, float)):
            s += ", t_f = %g s" % tf
        if self.ref.get("primary"):
            s += "; reference: %s" % self.ref["primary"]
        return s

    def floor(self):
        f = self.ref.get("error_floor")
        return f if isinstance(f, (int, float)) and f > 0 and math.isfinite(f) else None

    def order_info(self, scheme):
        o = self.orders.get(scheme, {})
        fit = o.get("order")
        nom = o.get("nominal_order")
        rng = o.get("range")
        fit = fit if isinstance(fit, (int, float)) and math.isfinite(fit) else None
        nom = nom if isinstance(nom, (int, float)) else None
        if not (isinstance(rng, list) and len(rng) == 2
                and all(isinstance(x, (int, float)) for x in rng)):
            rng = None
        return fit, nom, rng


def _floor_line(ax, st):
    f = st.floor()
    if f:
        ax.axhline(f, color="grey", ls=":", lw=1.2, zorder=1)
        ax.annotate("error floor %.1e (reference accuracy)" % f, xy=(1.0, f),
                    xycoords=("axes fraction", "data"), xytext=(-4, 3),
                    textcoords="offset points", ha="right", va="bottom", fontsize=8,
                    color="dimgrey")


def _slope_labels(ax, labels):
    """Write the slope labels left of the finest points, nudged apart vertically (in decades)
    so that schemes with the same errors (e.g. two first-order ones) stay readable."""
    if not labels:
        return
    ly = np.log10([y for _, y, _, _ in labels])
    span = max(np.ptp(ly), 1.0)
    sep = 0.035 * span
    order = np.argsort(ly)
    placed = ly.copy()
    for k in range(1, len(order)):
        a, b = order[k - 1], order[k]
        if placed[b] < placed[a] + sep and abs(labels[a][0] / labels[b][0] - 1) < 0.5:
            placed[b] = placed[a] + sep
    for (x, _, text, c), y in zip(labels, placed):
        ax.annotate(text, xy=(x, 10 ** y), xytext=(-6, 0), textcoords="offset points",
                    ha="right", va="center", fontsize=8.5, color=c)


def _in_range(h, rng):
    if rng is None:
        return np.ones(len(h), bool)
    lo, hi = min(rng), max(rng)
    return (h >= lo * (1 - 1e-9)) & (h <= hi * (1 + 1e-9))


def plot_convergence(st, out):
    pc.apply_style()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(16, 10))
    cv = st.cv
    fixed = [s for s in st.schemes if st.kind[s] == "dt" and len(st.rows(cv, s))]
    adapt = [s for s in st.schemes if st.kind[s] == "tol" and len(st.rows(cv, s))]

    slope_labels = []
    for s in fixed:
        i = st.rows(cv, s)
        h, e = cv["h"][i], cv["error"][i]
        o = np.argsort(h)
        h, e = h[o], e[o]
        fit, nom, rng = st.order_info(s)
        c = st.colors[s]
        lab = s + (" (fitted order %.2f)" % fit if fit is not None else " (no fit)")
        ax1.plot(h, e, "-", color=c, lw=1.6, label=lab, zorder=3)
        used = _in_range(h, rng)
        ax1.plot(h[used], e[used], "o", color=c, ms=6, zorder=4)
        ax1.plot(h[~used], e[~used], "o", mfc="white", mec=c, ms=6, zorder=4)
        p = nom if nom is not None else (round(fit) if fit is not None else None)
        if p:
            h0, e0 = h[-1], e[-1]  # coarsest point
            hh = np.array([h[0], h0])
            ax1.plot(hh, e0 * (hh / h0) ** p, ls=(0, (4, 3)), color="black", lw=1.0, alpha=0.75,
                     zorder=5)
            slope_labels.append((h[0], e0 * (h[0] / h0) ** p,
                                 "slope %g" % p + ("" if fit is None else " (fit %.2f)" % fit), c))
    _slope_labels(ax1, slope_labels)
    ax1.set_xscale("log")
    ax1.set_yscale("log")
    _floor_line(ax1, st)
    ax1.set_xlabel("time step dt (s)")
    ax1.set_ylabel(ERR_LABEL)
    ax1.set_title("fixed-step schemes: error against dt\n(black dashed: nominal slope from the "
                  "coarsest point; open markers: outside the fitted range)")
    # Room on the left for the slope labels.
    if fixed:
        hmin = min(cv["h"][st.rows(cv, s)].min() for s in fixed)
        hmax = max(cv["h"][st.rows(cv, s)].max() for s in fixed)
        ax1.set_xlim(hmin / 6, hmax * 1.5)
        ax1.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, frameon=False)
    else:
        ax1.text(0.5, 0.5, "no fixed-step scheme", transform=ax1.transAxes, ha="center")

    tmin, tmax = math.inf, 0
    for s in adapt:
        i = st.rows(cv, s)
        h, e = cv["h"][i], cv["error"][i]
        o = np.argsort(h)
        h, e = h[o], e[o]
        tmin, tmax = min(tmin, h.min()), max(tmax, h.max())
        fit, nom, rng = st.order_info(s)
        c = st.colors[s]
        lab = s
        if nom is not None:
            lab += ", order %g" % nom
        if fit is not None:
            lab += r" (error $\propto$ tol$^{%.2f}$)" % fit
        used = _in_range(h, rng)
        ax2.plot(h, e, "-", color=c, lw=1.6, label=lab, zorder=3)
        ax2.plot(h[used], e[used], "s", color=c, ms=6, zorder=4)
        ax2.plot(h[~used], e[~used], "s", mfc="white", mec=c, ms=6, zorder=4)
    if adapt:
        tt = np.array([tmin, tmax])
        ax2.plot(tt, tt, color="black", ls="--", lw=1.0, label="error = tol", zorder=2)
        ax2.set_xscale("log")
        ax2.set_yscale("log")
        ax2.set_xlim(tmin / 2, tmax * 2)
        ax2.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, frameon=False)
    else:
        ax2.text(0.5, 0.5, "no adaptive scheme", transform=ax2.transAxes, ha="center")
    _floor_line(ax2, st)
    ax2.set_xlabel("tolerance tol (rtol = atol = tol)")
    ax2.set_ylabel(ERR_LABEL)
    ax2.set_title("adaptive schemes: error against tolerance\n(open markers: outside the "
                  "fitted range)")
    fig.suptitle("Convergence: %s" % st.title(), fontsize=13)
    fig.subplots_adjust(left=0.07, right=0.985, top=0.87, bottom=0.22, wspace=0.2)
    return pc.save_png(fig, out)


def plot_work_precision(st, out):
    pc.apply_style()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(16, 9))
    wp = st.wp
    handles = []
    for s in st.schemes:
        i = st.rows(wp, s)
        if not len(i):
            continue
        c = st.colors[s]
        fixed = st.kind[s] == "dt"
        style = dict(color=c, ls="-" if fixed else "--", marker="o" if fixed else "s", ms=5,
                     lw=1.5)
        j = i[np.argsort(-wp["h"][i])]  # coarse to fine, the order of the study
        h, = ax1.plot(wp["rhs_evals"][j], wp["error"][j],
                      label="%s (%s)" % (s, "fixed dt" if fixed else "adaptive"), **style)
        handles.append(h)
        w = wp["wall_s_median"][j]
        ok = np.isfinite(w) & (w > 0)
        ax2.plot(w[ok], wp["error"][j][ok], **style)
    for ax in (ax1, ax2):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylabel(ERR_LABEL)
        _floor_line(ax, st)
    ax1.set_xlabel("right-hand-side evaluations")
    ax1.set_title("error against right-hand-side evaluations")
    ax2.set_xlabel("wall time per integration, median of repeats (s)")
    ax2.set_title("error against wall time")
    fig.legend(handles=handles, loc="lower center", ncol=5, frameon=False,
               bbox_to_anchor=(0.5, 0.005))
    fig.suptitle("Work-precision: %s" % st.title(), fontsize=13)
    fig.subplots_adjust(left=0.07, right=0.985, top=0.9, bottom=0.17, wspace=0.2)
    return pc.save_png(fig, out)


def main():
    a = pc.figure_parser(PROG, __doc__, "output directory of `varp converge`").parse_args()
    st = Study(pc.require_dir(a.dir))
    od = pc.png_dir(a)
    c = plot_convergence(st, os.path.join(od, "convergence.png"))
    w = plot_work_precision(st, os.path.join(od, "work_precision.png"))
    pc.report_written([c, w])
    return 0


if __name__ == "__main__":
    pc.run_main(PROG, main)
