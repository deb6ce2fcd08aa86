#!/usr/bin/python3
"""Figure panels of the double-VARP paper (Section 3.3) for varp flight results.

  plot_flight.py DIR [--png-out PNG_DIR] [--window T0,T1]
      DIR holds trajectory.csv and config.ini (summary.json optional) as written by
      `varp simulate` / `varp reproduce`; writes trajectory.png (panel a: the path in 3D from two
      viewpoints) and control.png (panel b: effort, torques, distance, inclination, rotor speeds)
      into PNG_DIR (default DIR/figures).
  plot_flight.py --all PAPER_DIR [--png-out PNG_DIR]
      every scenario subdirectory of PAPER_DIR (e.g. results/paper): the figures of scenario S
      go to PNG_DIR/S/ (default PAPER_DIR/figures/S/).
  plot_flight.py --overlay DIR1 DIR2 ... [--labels a,b,...] --png-out PNG_DIR
      overlays the trajectories (two 3D views, distance and inclination against time) in
      PNG_DIR/overlay.png (a --png-out ending in .png names the file itself).

--out is the same option as --png-out.
"""

import argparse
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402
from plot_common import InputError, np, plt  # noqa: E402

PROG = "plot_flight.py"
TRAJ_COLS = ["t", "qx", "qy", "qz", "R33", "dist", "tilt_deg", "effort", "tau_x", "tau_y", "tau_z",
             "rpm1", "rpm2", "rpm3", "rpm4", "target_index", "target_x", "target_y", "target_z"]
ROTOR_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"]
ROTOR_STYLES = ["-", "--", "-.", (0, (1, 1.2))]  # rotors that coincide stay distinguishable
VIEWS = [((25, -60), "view 1: equal axis scales"),
         ((10, 30), "view 2: each axis scaled to the data")]


class Flight:
    """One flight directory: trajectory, configuration and the events derived from them."""

    def __init__(self, d):
        self.dir = d
        tpath = os.path.join(d, "trajectory.csv")
        cpath = os.path.join(d, "config.ini")
        pc.require_file(tpath)
        pc.require_file(cpath)
        with open(tpath) as f:
            header = f.readline().strip().split(",")
        cols = TRAJ_COLS + (["clearance"] if "clearance" in header else [])
        self.tr = pc.load_csv(tpath, cols, min_rows=2)
        t = self.tr["t"]
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0):
            raise InputError("%s: column t is not finite and non-decreasing" % tpath)
        for c in ("qx", "qy", "qz"):
            if not np.all(np.isfinite(self.tr[c])):
                raise InputError("%s: column %s has non-finite values" % (tpath, c))
        self._mask_stop_row(tpath)
        self.ini = pc.load_ini(cpath)
        self.summary = pc.load_json(os.path.join(d, "summary.json"), required=False)
        self.name = self._scenario_name(cpath)
        self.figure = self._paper_figure()

        ini = self.ini
        self.start_cfg = pc.parse_vec(pc.ini_get(ini, cpath, "init", "q", "0,0,0"), 3,
                                      cpath + " [init] q")
        cfg_targets = [pc.parse_vec(pc.ini_get(ini, cpath, "target", "q"), 3,
                                    cpath + " [target] q")]
        cfg_targets += pc.parse_vec_list(pc.ini_get(ini, cpath, "target", "list", ""),
                                         cpath + " [target] list")
        self.mode = pc.ini_get(ini, cpath, "target", "mode", "fixed")

        # Targets as the simulation activated them (authoritative for random shift times).
        idx = self.tr["target_index"]
        tgt = np.column_stack([self.tr["target_x"], self.tr["target_y"], self.tr["target_z"]])
        self.targets = []      # (index, position) in activation order
        self.shifts = []       # (time, row) at which the active target changed
        for i in range(len(t)):
            if i == 0 or idx[i] != idx[i - 1]:
                self.targets.append((int(idx[i]), tgt[i]))
                if i > 0:
                    self.shifts.append((t[i], i))
        # Targets of the configuration that never became active within the flight.
        active = {k for k, _ in self.targets}
        self.inactive = [(k, np.array(p)) for k, p in enumerate(cfg_targets) if k not in active]
        self.n_targets = max(len(cfg_targets), len(active))

        # Impulsive disturbances, marked at the position at the impulse time.
        imp = pc.parse_impulses(pc.ini_get(ini, cpath, "disturbance", "impulses", ""),
                                cpath + " [disturbance] impulses")
        self.impulses = []     # (time, position, force)
        for ti, f, _ in imp:
            if t[0] <= ti <= t[-1]:
                p = np.array([np.interp(ti, t, self.tr[c]) for c in ("qx", "qy", "qz")])
                self.impulses.append((ti, p, f))
            else:
                pc.warn(PROG, "%s: impulse at t=%g s lies outside the recorded flight [%g, %g] s"
                        % (cpath, ti, t[0], t[-1]))
        try:
            nrand = int(float(pc.ini_get(ini, cpath, "disturbance", "random_count", "0")))
        except ValueError:
            raise InputError("%s: [disturbance] random_count is not a number" % cpath)
        if nrand > 0:
            pc.warn(PROG, "%s: %d random impulse(s) are drawn from the seed and not listed in "
                    "config.ini; they are not marked" % (cpath, nrand))

        # Spherical obstacles (config.ini [obstacles] spheres) and the vehicle's body radius, and
        # the closest approach: the clearance |q - c_j| - r_j - body_radius along the recorded
        # path (the summary's min_clearance, measured on the chords, names the time if present).
        self.spheres = pc.parse_spheres(pc.ini_get(ini, cpath, "obstacles", "spheres", ""),
                                        cpath + " [obstacles] spheres")
        met = self.summary.get("obstacles") if isinstance(self.summary, dict) else None
        if isinstance(met, list):  # the summary lists every sphere met, random ones included
            try:
                self.spheres = [([float(x) for x in o["centre"]], float(o["radius"])) for o in met]
            except (KeyError, TypeError, ValueError):
                raise InputError("%s: 'obstacles' is not a list of {centre, radius}" % os.path.join(d, "summary.json"))
        try:
            self.body_radius = float(pc.ini_get(ini, cpath, "vehicle", "body_radius", "0"))
        except ValueError:
            raise InputError("%s: [vehicle] body_radius is not a number" % cpath)
        self.closest = None    # (time, position, clearance, obstacle index)
        if self.spheres:
            p = self.pos()
            clr = np.array([np.linalg.norm(p - np.array(c), axis=1) - r - self.body_radius
                            for c, r in self.spheres])
            if "clearance" not in self.tr:
                self.tr["clearance"] = clr.min(axis=0)
            i = int(np.nanargmin(clr.min(axis=0)))
            j = int(np.nanargmin(clr[:, i]))
            tc, mc = t[i], clr[j, i]
            mcl = self.summary.get("min_clearance") if isinstance(self.summary, dict) else None
            if isinstance(mcl, dict) and all(isinstance(mcl.get(k), (int, float))
                                             for k in ("m", "obstacle", "t_s")):
                tc, mc, j = float(mcl["t_s"]), float(mcl["m"]), int(mcl["obstacle"])
            q = np.array([np.interp(tc, t, self.tr[c]) for c in ("qx", "qy", "qz")])
            self.closest = (tc, q, mc, j)

        # Hover speed from the vehicle parameters (3048 RPM for the paper's OS4 values).
        try:
            m = float(pc.ini_get(ini, cpath, "vehicle", "mass", "nan"))
            g = float(pc.ini_get(ini, cpath, "vehicle", "g", "nan"))
            b = float(pc.ini_get(ini, cpath, "vehicle", "b", "nan"))
            self.hover_rpm = math.sqrt(m * g / (2 * b)) * 60 / (2 * math.pi)
        except (ValueError, ZeroDivisionError):
            self.hover_rpm = float("nan")
        if not math.isfinite(self.hover_rpm):
            self.hover_rpm = pc.HOVER_RPM
        self.rpm_band = []
        for key in ("w_min", "w_max"):
            try:
                w = float(pc.ini_get(ini, cpath, "vehicle", key, "nan"))
            except ValueError:
                raise InputError("%s: [vehicle] %s is not a number" % (cpath, key))
            if math.isfinite(w):
                self.rpm_band.append((key, w * 60 / (2 * math.pi)))

    def _mask_stop_row(self, tpath):
        """A stopped flight (e.g. diverged) ends with a row whose derived columns (tilt, effort,
        torques, rotor speeds) are all written as 0 although the attitude is tilted: they were
        not evaluated. Plot them as gaps rather than as a drop to zero."""
        tr = self.tr
        derived = ["tilt_deg", "effort", "tau_x", "tau_y", "tau_z", "rpm1", "rpm2", "rpm3", "rpm4"]
        last = len(tr["t"]) - 1
        if all(tr[c][last] == 0 for c in derived):
            r33 = tr["R33"][last]
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, r33)))) if math.isfinite(r33) else 0
            if tilt > 1e-3:
                for c in derived:
                    tr[c][last] = math.nan
                pc.warn(PROG, "%s: the last row (t=%g s) has tilt, effort, torques and rotor "
                        "speeds all 0 although R33=%.6g (tilt %.3g deg); not plotted"
                        % (tpath, tr["t"][last], r33, tilt))

    def _scenario_name(self, cpath):
        if isinstance(self.summary, dict) and self.summary.get("scenario"):
            return str(self.summary["scenario"])
        with open(cpath) as f:
            for line in f:
                if line.startswith("# scenario:"):
                    return line.split(":", 1)[1].strip()
        return os.path.basename(os.path.normpath(self.dir))

    def _paper_figure(self):
        """The paper figure of this scenario, from the parent's summary.csv, if present."""
        path = os.path.join(os.path.dirname(os.path.normpath(self.dir)), "summary.csv")
        if not os.path.isfile(path):
            return ""
        try:
            s = pc.load_csv(path, [], text=["scenario", "figure"], min_rows=0)
        except InputError:
            return ""
        for n, fig in zip(s["scenario"], s["figure"]):
            if n == self.name:
                return fig
        return ""

    # -- derived quantities -------------------------------------------------------------------
    def pos(self):
        return np.column_stack([self.tr["qx"], self.tr["qy"], self.tr["qz"]])

    def start(self):
        return self.pos()[0]

    def target_label(self, k):
        return "T" if self.n_targets == 1 else "T%d" % (k + 1)

    def title(self):
        s = "Scenario %s" % self.name
        if self.figure:
            s += " (paper %s)" % self.figure
        return s

    def params_line(self):
        g = self.ini.get("gains", {})
        sim = self.ini.get("sim", {})
        ctl = self.ini.get("controller", {})
        parts = ["C1=%s" % g.get("C1", "?"), "l1=%s" % g.get("l1", "?"),
                 "C2=%s" % g.get("C2", "?"), "l2=%s" % g.get("l2", "?"),
                 "C_eta=%s" % g.get("Ceta", "?"), "mu=%s" % g.get("mu", "?"),
                 "tau2 frame: %s" % ctl.get("tau2_frame", "?"),
                 "%s, dt=%s s, tf=%s s" % (sim.get("integrator", "?"), sim.get("dt", "?"),
                                           sim.get("tf", "?"))]
        return "VARP parameters: " + ", ".join(parts)

    def status_line(self):
        s = self.summary
        if not isinstance(s, dict):
            return ""
        out = ["status %s" % s.get("status", "?")]
        if s.get("reason"):
            out[0] += " (%s)" % s["reason"]
        tt = s.get("time_to_target")
        if isinstance(tt, (int, float)):
            out.append("time to target %.2f s" % tt)
        fd = s.get("final_distance")
        if isinstance(fd, (int, float)):
            out.append("final distance %.3g m" % fd)
        if s.get("realizable") is False:
            ut = s.get("unrealizable_time")
            out.append("rotor speeds outside [w_min, w_max]" +
                       (" for %.3g s" % ut if isinstance(ut, (int, float)) else ""))
        mc = s.get("min_clearance")
        if isinstance(mc, dict) and isinstance(mc.get("m"), (int, float)):
            out.append("min clearance %.3g m (obstacle %d, t=%.1f s)"
                       % (mc["m"], mc.get("obstacle", -1), mc.get("t_s", float("nan"))))
        mf = s.get("min_forbidden_distance")
        if isinstance(mf, dict) and isinstance(mf.get("rad"), (int, float)):
            out.append("min distance to a forbidden attitude %.3g rad (t=%.1f s)"
                       % (mf["rad"], mf.get("t_s", float("nan"))))
        if "targets_reached" in s:
            out.append("targets reached %s of %d" % (s["targets_reached"], self.n_targets))
        return ", ".join(out)

    def events(self):
        """(time, kind) of impulses and target shifts, for marking the time axes."""
        ev = [(ti, "impulse") for ti, _, _ in self.impulses]
        ev += [(ts, "shift") for ts, _ in self.shifts]
        return sorted(ev)

    def early_window(self):
        t = self.tr["t"]
        t0, t1 = t[0], t[-1]
        ev = self.events()
        if ev:
            te = ev[0][0]
            lo = max(t0, te - 2.0)
            return lo, min(t1, lo + 10.0), "around the first %s" % ev[0][1]
        return t0, min(t1, t0 + 10.0), "first %g s" % (min(t1, t0 + 10.0) - t0)


# -- 3D trajectory --------------------------------------------------------------------------------
def _ideal_chain(fl):
    pts = [fl.start()] + [p for _, p in fl.targets]
    return np.array(pts)


def _set_3d_limits(ax, pts, equal):
    lo = pts.min(axis=0)
    hi = pts.max(axis=0)
    span = hi - lo
    if equal:
        s = max(span.max(), 1e-3) * 1.08
        mid = (lo + hi) / 2
        lo, hi = mid - s / 2, mid + s / 2
        ax.set_box_aspect((1, 1, 1), zoom=1.1)
    else:
        s = np.maximum(span, max(1e-3, 1e-3 * span.max()))
        mid = (lo + hi) / 2
        lo, hi = mid - 0.54 * s, mid + 0.54 * s
        ax.set_box_aspect((1, 1, 0.9), zoom=1.1)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])


def _label_axes_3d(ax):
    ax.set_xlabel("x (m)", labelpad=8)
    ax.set_ylabel("y (m)", labelpad=8)
    ax.set_zlabel("z (m)", labelpad=8)


def _place_labels(ax, items):
    """Label 3D points in the projected plane, offset by a few points, moving a label to
    another corner of its point when it would overlap an earlier one. Limits and view must be
    final (the projection is taken now)."""
    from mpl_toolkits.mplot3d import proj3d
    M = ax.get_proj()
    pts = []
    for p, _, _ in items:
        x, y, _ = proj3d.proj_transform(p[0], p[1], p[2], M)
        pts.append((x, y))
    pts = np.array(pts)
    # Scale of the projected plane: the projected corners of the axes box.
    xl, yl, zl = ax.get_xlim(), ax.get_ylim(), ax.get_zlim()
    corners = np.array([proj3d.proj_transform(a, b, c, M)[:2]
                        for a in xl for b in yl for c in zl])
    scale = max(np.ptp(corners[:, 0]), np.ptp(corners[:, 1]), 1e-12)
    offsets = [(7, 7), (7, -18), (-26, 7), (-26, -18), (7, 20), (7, -30)]
    used = []  # (projected point, offset index)
    for (p2, (_, text, style)) in zip(pts, items):
        choice = 0
        for j in range(len(offsets)):
            clash = any(np.hypot(*(p2 - q)) < 0.05 * scale and jj == j for q, jj in used)
            if not clash:
                choice = j
                break
        used.append((p2, choice))
        ax.annotate(text, xy=(p2[0], p2[1]), xycoords="data", xytext=offsets[choice],
                    textcoords="offset points", zorder=8,
                    bbox=dict(boxstyle="round,pad=0.12", fc="white", ec="none", alpha=0.7),
                    **style)


def _draw_markers_3d(ax, fl, with_labels=True, ideal=True):
    handles = []
    if ideal:
        ch = _ideal_chain(fl)
        h, = ax.plot(ch[:, 0], ch[:, 1], ch[:, 2], "k--", lw=1.2, label="ideal path")
        handles.append(h)
    s = fl.start()
    tg = np.array([p for _, p in fl.targets])
    h = ax.scatter(tg[:, 0], tg[:, 1], tg[:, 2], marker="x", s=90, c="magenta", linewidths=2.2,
                   depthshade=False, label="target", zorder=5)
    handles.append(h)
    if fl.inactive:
        ia = np.array([p for _, p in fl.inactive])
        h = ax.scatter(ia[:, 0], ia[:, 1], ia[:, 2], marker="x", s=60, c="grey", linewidths=1.5,
                       depthshade=False, label="target never activated")
        handles.append(h)
    if with_labels:
        items = [(s, "S", dict(fontsize=12, fontweight="bold", color="black"))]
        seen = {}
        for k, p in fl.targets:
            key = tuple(np.round(p, 9))
            lab = fl.target_label(k)
            seen[key] = seen[key] + "," + lab if key in seen else lab
        for key, lab in seen.items():
            items.append((np.array(key), lab,
                          dict(fontsize=12, fontweight="bold", color="darkmagenta")))
        for k, p in fl.inactive:
            items.append((p, fl.target_label(k), dict(fontsize=10, color="grey")))
        _place_labels(ax, items)
    if fl.impulses:
        ip = np.array([p for _, p, _ in fl.impulses])
        h = ax.scatter(ip[:, 0], ip[:, 1], ip[:, 2], marker="*", s=220, c="red",
                       depthshade=False, label="impulse hit", zorder=6)
        handles.append(h)
    if fl.mode == "timed" and fl.shifts:
        sp = fl.pos()[[i for _, i in fl.shifts]]
        h = ax.scatter(sp[:, 0], sp[:, 1], sp[:, 2], marker="^", s=60, facecolors="none",
                       edgecolors="darkmagenta", linewidths=1.5, depthshade=False,
                       label="position at target shift")
        handles.append(h)
    return handles


# -- obstacles -------------------------------------------------------------------------------------
OBSTACLE_COLOR = "#8c564b"


def _draw_spheres_3d(ax, fl):
    """Each obstacle as a sphere surface to scale."""
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, np.pi, 20))
    for c, r in fl.spheres:
        ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                        c[2] + r * np.cos(v), color=OBSTACLE_COLOR, alpha=0.35, linewidth=0,
                        shade=True, zorder=2)


def _sphere_points(fl):
    """The extreme points of the spheres along each axis (so that the limits include them)."""
    pts = []
    for c, r in fl.spheres:
        for k in range(3):
            for sgn in (-1, 1):
                q = np.array(c, float)
                q[k] += sgn * r
                pts.append(q)
    return np.array(pts) if pts else np.zeros((0, 3))


def _plan_view(ax, fl, i, j, title):
    """Projection on the plane of axes (i, j): the path, the spheres as circles of their true
    radius (a sphere projects on a circle of its radius), the body radius as a dashed circle
    around the centre of mass at the closest approach, start, targets and the closest point."""
    from matplotlib.patches import Circle
    p = fl.pos()
    names = "xyz"
    for k, (c, r) in enumerate(fl.spheres):
        ax.add_patch(Circle((c[i], c[j]), r, fc=OBSTACLE_COLOR, ec=OBSTACLE_COLOR, alpha=0.35,
                            lw=1.2, label="obstacle (true radius)" if k == 0 else None))
    ax.plot(p[:, i], p[:, j], color="tab:blue", lw=1.5, label="trajectory (centre of mass)")
    ax.plot([p[0, i]], [p[0, j]], "o", mfc="none", mec="red", ms=10, mew=1.6)
    ax.annotate("S", (p[0, i], p[0, j]), xytext=(6, 6), textcoords="offset points",
                fontweight="bold")
    tg = np.array([q for _, q in fl.targets])
    ax.plot(tg[:, i], tg[:, j], "x", color="magenta", ms=10, mew=2.2, label="target")
    if fl.closest:
        tc, q, mc, k = fl.closest
        ax.add_patch(Circle((q[i], q[j]), fl.body_radius, fc="none", ec="black", ls="--", lw=1.3,
                            label="body radius %.2f m at the closest approach" % fl.body_radius))
        ax.plot([q[i]], [q[j]], "o", color="black", ms=5)
        c = np.array(fl.spheres[k][0])
        d = c - q
        n = np.linalg.norm(d)
        if n > 0:  # the gap: from the body's edge towards the sphere's surface
            a = q + d / n * fl.body_radius
            b = q + d / n * (n - fl.spheres[k][1])
            ax.plot([a[i], b[i]], [a[j], b[j]], color="red", lw=2.0)
        ax.annotate("closest: clearance %.3g m\nat t = %.1f s (obstacle %d)" % (mc, tc, k),
                    (q[i], q[j]), xytext=(12, -30), textcoords="offset points", fontsize=10,
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="grey", alpha=0.9),
                    arrowprops=dict(arrowstyle="-", color="grey"))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("%s (m)" % names[i])
    ax.set_ylabel("%s (m)" % names[j])
    ax.set_title(title)
    ax.grid(True, alpha=0.3)


def plot_trajectory_obstacles(fl, out):
    """With obstacles: one 3-D view (equal scales, spheres as surfaces) and the two plan views
    from above (x, y) and from the side (x, z)."""
    pc.apply_style()
    fig = plt.figure(figsize=(16, 10))
    gs = fig.add_gridspec(2, 2, width_ratios=[1.25, 1], hspace=0.28, wspace=0.12, left=0.02,
                          right=0.97, top=0.88, bottom=0.14)
    p = fl.pos()
    tg = np.array([q for _, q in fl.targets])
    allpts = np.vstack([p, tg, _sphere_points(fl)])
    ax = fig.add_subplot(gs[:, 0], projection="3d")
    _draw_spheres_3d(ax, fl)
    (elev, azim), sub = VIEWS[0]
    _set_3d_limits(ax, allpts, equal=True)
    ax.view_init(elev=elev, azim=azim)
    hs = _draw_markers_3d(ax, fl)
    for h in hs[:1]:  # the ideal path (the straight chain) under the flown one
        h.set_color("grey")
        h.set_linewidth(0.9)
    h_traj, = ax.plot(p[:, 0], p[:, 1], p[:, 2], color="tab:blue", lw=2.0, zorder=6,
                      label="trajectory (centre of mass)")
    handles = [h_traj] + hs
    if fl.closest:
        q = fl.closest[1]
        handles.append(ax.scatter([q[0]], [q[1]], [q[2]], s=40, c="black", depthshade=False,
                                  label="closest approach", zorder=9))
    _label_axes_3d(ax)
    ax.set_title("%s (elev %d, azim %d); obstacles to scale" % (sub, elev, azim))
    _plan_view(fig.add_subplot(gs[0, 1]), fl, 0, 1, "from above (x, y)")
    ax2 = fig.add_subplot(gs[1, 1])
    _plan_view(ax2, fl, 0, 2, "from the side (x, z)")
    h2, l2 = ax2.get_legend_handles_labels()
    fig.legend(handles=handles + [h for h, l in zip(h2, l2) if l.startswith(("obstacle", "body"))],
               loc="lower center", ncol=4, frameon=False, bbox_to_anchor=(0.5, 0.03))
    fig.suptitle("%s: target approaching trajectory among %d obstacle(s)\n%s"
                 % (fl.title(), len(fl.spheres), fl.params_line()), fontsize=13)
    st = fl.status_line()
    if st:
        fig.text(0.5, 0.008, st, ha="center", va="bottom", fontsize=10)
    return pc.save_png(fig, out)


def plot_trajectory(fl, out):
    if fl.spheres:
        return plot_trajectory_obstacles(fl, out)
    pc.apply_style()
    fig = plt.figure(figsize=(16, 9.5))
    p = fl.pos()
    tg = np.array([q for _, q in fl.targets])
    allpts = np.vstack([p, tg] + ([np.array([q for _, q in fl.inactive])] if fl.inactive else []))
    handles = []
    for j, ((elev, azim), sub) in enumerate(VIEWS):
        ax = fig.add_subplot(1, 2, j + 1, projection="3d")
        h_traj, = ax.plot(p[:, 0], p[:, 1], p[:, 2], color="tab:blue", lw=1.6,
                          label="trajectory (centre of mass)")
        ends = np.array([p[0], p[-1]])
        h_ends = ax.scatter(ends[:, 0], ends[:, 1], ends[:, 2], s=160, facecolors="none",
                            edgecolors="red", linewidths=1.8, depthshade=False,
                            label="start / arrival", zorder=7)
        _set_3d_limits(ax, allpts, equal=(j == 0))
        ax.view_init(elev=elev, azim=azim)
        hs = _draw_markers_3d(ax, fl)
        _label_axes_3d(ax)
        ax.set_title("%s (elev %d, azim %d)" % (sub, elev, azim))
        if j == 0:
            handles = [h_traj, h_ends] + hs
    fig.suptitle("%s: target approaching trajectory\n%s" % (fl.title(), fl.params_line()),
                 fontsize=13)
    notes = []
    for ti, q, f in fl.impulses:
        notes.append("impulse t=%g s, F=(%g, %g, %g) N at (%.2f, %.2f, %.2f) m"
                     % (ti, f[0], f[1], f[2], q[0], q[1], q[2]))
    for ts, _ in fl.shifts:
        notes.append("target shift t=%.2f s" % ts)
    st = fl.status_line()
    foot = st + ("" if not notes else ("\n" if st else "") + "; ".join(notes))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False,
               bbox_to_anchor=(0.5, 0.045))
    if foot:
        fig.text(0.5, 0.012, foot, ha="center", va="bottom", fontsize=10)
    fig.subplots_adjust(left=0.0, right=0.97, top=0.88, bottom=0.12, wspace=0.16)
    return pc.save_png(fig, out)


# -- control figures ------------------------------------------------------------------------------
def _mark_events(ax, fl, legend=False):
    done = set()
    for te, kind in fl.events():
        color = pc.IMPULSE_COLOR if kind == "impulse" else pc.SHIFT_COLOR
        lab = None
        if legend and kind not in done:
            lab = "impulse" if kind == "impulse" else "target shift"
            done.add(kind)
        ax.axvline(te, color=color, ls=":", lw=1.3, label=lab, zorder=1)


def _rpm_panel(ax, fl, mask, title, hover=True):
    t = fl.tr["t"][mask]
    any_finite = False
    for i in range(4):
        r = fl.tr["rpm%d" % (i + 1)][mask]
        any_finite |= bool(np.any(np.isfinite(r)))
        ax.plot(t, r, color=ROTOR_COLORS[i], ls=ROTOR_STYLES[i], lw=1.3,
                label="rotor %d" % (i + 1))
    # Realizable band [w_min, w_max], drawn only when the speeds come near it (within 5%).
    rp = np.concatenate([fl.tr["rpm%d" % (i + 1)][mask] for i in range(4)])
    rp = rp[np.isfinite(rp)]
    if len(rp):
        lo, hi = rp.min(), rp.max()
        for key, w in fl.rpm_band:
            if (key == "w_max" and hi > 0.95 * w) or (key == "w_min" and lo < 1.05 * w):
                ax.axhline(w, color="dimgrey", ls="-.", lw=1.4, zorder=4,
                           label="%s %.0f RPM" % (key, w))
    if hover:
        ax.axhline(fl.hover_rpm, color=pc.HOVER_COLOR, ls="--", lw=2.2, zorder=5,
                   label="hover %.0f RPM" % fl.hover_rpm)
    if not any_finite:
        ax.text(0.5, 0.5, "rotor speeds not available (nan)", transform=ax.transAxes,
                ha="center", va="center", color="grey")
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("rotor speed (RPM)")
    ax.ticklabel_format(axis="y", useOffset=False)


def _clearance_panel(ax, fl):
    t = fl.tr["t"]
    ax.plot(t, fl.tr["clearance"], color=OBSTACLE_COLOR, label="clearance to the nearest obstacle")
    ax.axhline(0, color="red", lw=1.2, ls="-", label="contact (collision below)")
    if fl.closest:
        tc, _, mc, k = fl.closest
        ax.plot([tc], [mc], "o", color="black")
        ax.annotate("min %.3g m at t = %.1f s (obstacle %d)" % (mc, tc, k), (tc, mc),
                    xytext=(10, 12), textcoords="offset points", fontsize=10)
    _mark_events(ax, fl)
    ax.set_title(r"clearance $\min_j\,|q - c_j| - r_j - r_{body}$ (body radius %.2f m)"
                 % fl.body_radius)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("clearance (m)")
    ax.legend(loc="upper right")


def plot_control(fl, out, window=None):
    pc.apply_style()
    tr = fl.tr
    t = tr["t"]
    clear = "clearance" in tr
    fig = plt.figure(figsize=(16, 14 if clear else 11))
    gs = fig.add_gridspec(4 if clear else 3, 6, hspace=0.5 if clear else 0.42, wspace=0.9,
                          left=0.06, right=0.985, top=0.92 if clear else 0.9, bottom=0.05)
    if clear:
        _clearance_panel(fig.add_subplot(gs[3, :]), fl)

    ax = fig.add_subplot(gs[0, 0:3])
    ax.plot(t, tr["effort"], color="tab:blue")
    _mark_events(ax, fl)
    ax.set_title("control effort")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("effort (rad/s$^2$)")

    ax = fig.add_subplot(gs[0, 3:6])
    for c, col in zip(("tau_x", "tau_y", "tau_z"), ("tab:blue", "tab:orange", "tab:green")):
        ax.plot(t, tr[c], color=col, label=r"$\tau_%s$" % c[-1])
    _mark_events(ax, fl)
    ax.set_title(r"torque components $\tau_{VARP}$ (eq. 69)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("torque (N m)")
    ax.legend(loc="upper right", ncol=3)

    ax = fig.add_subplot(gs[1, 0:3])
    ax.plot(t, tr["dist"], color="tab:blue", label="distance")
    _mark_events(ax, fl, legend=True)
    s = fl.summary
    if isinstance(s, dict) and isinstance(s.get("time_to_target"), (int, float)) \
            and math.isfinite(s["time_to_target"]):
        ax.axvline(s["time_to_target"], color="tab:green", ls="--", lw=1.2,
                   label="settled (%.1f s)" % s["time_to_target"])
    ax.set_title("distance to the current target" if fl.shifts else "distance to target")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance (m)")
    ax.set_ylim(bottom=0)
    ax.legend(loc="best")

    ax = fig.add_subplot(gs[1, 3:6])
    ax.plot(t, tr["tilt_deg"], color="tab:blue")
    _mark_events(ax, fl)
    ax.set_title(r"inclination to vertical $\theta = \arccos(e_z^T R e_z)$")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$\theta$ (deg)")
    ax.set_ylim(bottom=0)

    ax = fig.add_subplot(gs[2, 0:2])
    _rpm_panel(ax, fl, np.ones(len(t), bool), "rotor speeds, whole flight")
    _mark_events(ax, fl)
    ax.legend(loc="upper right", ncol=1, fontsize=8)

    if window is None:
        w0, w1, why = fl.early_window()
    else:
        w0, w1 = window
        why = "chosen window"
    mask = (t >= w0) & (t <= w1)
    if mask.sum() < 2:
        raise InputError("%s: fewer than two samples in the window [%g, %g] s"
                         % (os.path.join(fl.dir, "trajectory.csv"), w0, w1))
    ax = fig.add_subplot(gs[2, 2:4])
    _rpm_panel(ax, fl, mask, "rotor speeds, %.4g-%.4g s (%s)" % (w0, w1, why))
    _mark_events(ax, fl)
    ax.set_xlim(w0, w1)

    ax = fig.add_subplot(gs[2, 4:6])
    rp = np.vstack([tr["rpm%d" % (i + 1)][mask] for i in range(4)])
    with np.errstate(invalid="ignore"):
        mean = np.mean(rp, axis=0)
    for i in range(4):
        ax.plot(t[mask], rp[i] - mean, color=ROTOR_COLORS[i], ls=ROTOR_STYLES[i], lw=1.3,
                label="rotor %d" % (i + 1))
    _mark_events(ax, fl)
    ax.set_xlim(w0, w1)
    ax.set_title("rotor speed minus 4-rotor mean, %.4g-%.4g s" % (w0, w1))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("speed difference (RPM)")
    ax.legend(loc="upper right", ncol=2, fontsize=8)

    st = fl.status_line()
    fig.suptitle("%s: control figures\n%s%s" % (fl.title(), fl.params_line(),
                                                  ("\n" + st) if st else ""), fontsize=12)
    return pc.save_png(fig, out)


# -- overlay --------------------------------------------------------------------------------------
def plot_overlay(flights, labels, out):
    pc.apply_style()
    fig = plt.figure(figsize=(16, 12))
    gs = fig.add_gridspec(2, 2, height_ratios=[1.7, 1], hspace=0.18, wspace=0.08, left=0.05,
                          right=0.98, top=0.89, bottom=0.06)
    cmap = plt.get_cmap("tab10")
    allpts = np.vstack([f.pos() for f in flights] +
                       [np.array([q for _, q in f.targets]) for f in flights])
    handles = []
    for j, ((elev, azim), sub) in enumerate(VIEWS):
        ax = fig.add_subplot(gs[0, j], projection="3d")
        hs = []
        for k, (f, lab) in enumerate(zip(flights, labels)):
            p = f.pos()
            h, = ax.plot(p[:, 0], p[:, 1], p[:, 2], color=cmap(k % 10), lw=1.5, label=lab)
            hs.append(h)
            ax.scatter([p[-1, 0]], [p[-1, 1]], [p[-1, 2]], s=110, facecolors="none",
                       edgecolors=cmap(k % 10), linewidths=1.5, depthshade=False)
            if f.impulses:
                ip = np.array([q for _, q, _ in f.impulses])
                ax.scatter(ip[:, 0], ip[:, 1], ip[:, 2], marker="*", s=160, c="red",
                           depthshade=False)
        _set_3d_limits(ax, allpts, equal=(j == 0))
        ax.view_init(elev=elev, azim=azim)
        hs += _draw_markers_3d(ax, flights[0])
        for f in flights[1:]:
            a = np.array([q for _, q in f.targets])
            b = np.array([q for _, q in flights[0].targets])
            if a.shape != b.shape or not np.allclose(a, b):
                ax.scatter(a[:, 0], a[:, 1], a[:, 2], marker="+", s=80, c="magenta",
                           depthshade=False)
        s0 = flights[0].start()
        hst = ax.scatter([s0[0]], [s0[1]], [s0[2]], s=160, facecolors="none", edgecolors="red",
                         linewidths=1.8, depthshade=False, label="start")
        _label_axes_3d(ax)
        ax.set_title("%s (elev %d, azim %d)" % (sub, elev, azim))
        if j == 0:
            handles = hs + [hst]
    fig.legend(handles=handles, loc="upper center", ncol=min(len(handles), 8), frameon=False,
               bbox_to_anchor=(0.5, 0.96))
    ax = fig.add_subplot(gs[1, 0])
    for k, (f, lab) in enumerate(zip(flights, labels)):
        ax.plot(f.tr["t"], f.tr["dist"], color=cmap(k % 10), label=lab)
    ax.set_title("distance to the current target")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance (m)")
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper right")
    ax = fig.add_subplot(gs[1, 1])
    for k, (f, lab) in enumerate(zip(flights, labels)):
        ax.plot(f.tr["t"], f.tr["tilt_deg"], color=cmap(k % 10), label=lab)
    ax.set_title("inclination to vertical")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$\theta$ (deg)")
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper right")
    names = sorted({f.name for f in flights})
    fig.suptitle("Overlay of %d flights (%s): %s" % (len(flights), ", ".join(names),
                                                     " vs ".join(labels)), fontsize=13)
    return pc.save_png(fig, out)


# -- driver ---------------------------------------------------------------------------------------
def plot_dir(d, od, window):
    fl = Flight(d)
    a = plot_trajectory(fl, os.path.join(od, "trajectory.png"))
    b = plot_control(fl, os.path.join(od, "control.png"), window)
    pc.report_written([a, b])


def parse_window(text):
    try:
        a, b = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("--window wants T0,T1 (s), got %r" % text)
    if not b > a:
        raise argparse.ArgumentTypeError("--window: T1 must exceed T0")
    return a, b


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.strip(), epilog=pc.EXIT_STATUS,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("dir", nargs="?", metavar="DIR", help="one flight directory (trajectory.csv, config.ini)")
    g.add_argument("--all", metavar="PAPER_DIR",
                   help="plot every scenario subdirectory of PAPER_DIR")
    g.add_argument("--overlay", nargs="+", metavar="DIR", help="overlay these flights")
    ap.add_argument("--labels", help="comma-separated legend labels for --overlay")
    ap.add_argument("--png-out", "--out", dest="png_out", metavar="PNG_DIR",
                    help="directory for the PNGs (default: DIR/figures, PAPER_DIR/figures; "
                         "required with --overlay)")
    ap.add_argument("--window", type=parse_window,
                    help="time window T0,T1 (s) of the early rotor-speed panels "
                         "(default: first 10 s, or from 2 s before the first impulse/shift)")
    a = ap.parse_args()

    if a.overlay:
        if not a.png_out:
            ap.error("--overlay needs --png-out PNG_DIR")
        labels = a.labels.split(",") if a.labels else [
            os.path.basename(os.path.normpath(d)) for d in a.overlay]
        if len(labels) != len(a.overlay):
            ap.error("--labels has %d label(s) for %d directories" % (len(labels), len(a.overlay)))
        flights = [Flight(d) for d in a.overlay]
        out = a.png_out if a.png_out.endswith(".png") else os.path.join(a.png_out, "overlay.png")
        pc.report_written([plot_overlay(flights, labels, out)])
        return 0
    if a.labels:
        ap.error("--labels is only for --overlay")

    if a.all:
        if not os.path.isdir(a.all):
            raise InputError("missing directory %s" % a.all)
        subs = sorted(e for e in os.listdir(a.all)
                      if os.path.isdir(os.path.join(a.all, e)) and any(
                          os.path.exists(os.path.join(a.all, e, f))
                          for f in ("trajectory.csv", "summary.json")))
        if not subs:
            raise InputError("%s has no scenario subdirectory (none holds trajectory.csv)"
                             % a.all)
        failed = []
        od = a.png_out or os.path.join(a.all, "figures")
        for s in subs:
            try:
                plot_dir(os.path.join(a.all, s), os.path.join(od, s), a.window)
            except InputError as e:
                sys.stderr.write("%s: error: %s\n" % (PROG, e))
                failed.append(s)
        if failed:
            sys.stderr.write("%s: error: %d of %d scenario(s) failed: %s\n"
                             % (PROG, len(failed), len(subs), ", ".join(failed)))
            return 1
        return 0

    plot_dir(pc.require_dir(a.dir), a.png_out or os.path.join(a.dir, "figures"), a.window)
    return 0


if __name__ == "__main__":
    pc.run_main(PROG, main)
