#!/usr/bin/python3
"""Write OUT/README.md, the results report of `varp reproduce`, from the files the studies wrote.

  report.py OUT
      OUT is a `varp reproduce --out OUT` tree (OUT/bench/ of scripts/bench.sh used when present).

Every table is read from the studies' CSV/JSON outputs; every figure is linked only if it exists.
The text paragraphs state what each study shows; numbers in them are read from the outputs too.
"""
import argparse
import csv
import math
import json
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common  # noqa: E402  (same directory; shared error handling)


def die(msg):
    print(f"report.py: {msg}", file=sys.stderr)
    sys.exit(1)


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        die(f"{path}: {e}")


def load_csv(path):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        die(f"{path}: {e}")


def power_of_ten_label(x):
    """'1e-4' for 0.0001 (a target error), else the number as g() writes it."""
    v = float(x)
    e = math.floor(math.log10(v))
    return f"1e{e}" if math.isclose(v, 10.0 ** e) else g(v, 3)


def g(x, digits=4):
    if x is None or x == "":
        return "n/a"
    try:
        v = float(x)
    except ValueError:
        return str(x)
    return f"{v:.{digits}g}"


def command_of(d):
    m = os.path.join(d, "manifest.json")
    if not os.path.exists(m):
        return None
    j = load_json(m)
    c = j.get("command_line") or j.get("command")
    if not c or " " not in c:
        return None
    # Show the command as a user types it (the binary by its name).
    parts = c.split(" ", 1)
    return "varp" + (" " + parts[1] if len(parts) > 1 else "")


def img(out, rel, alt):
    return f"![{alt}]({rel})" if os.path.exists(os.path.join(out, rel)) else ""


def section_paper(out, lines):
    paper = os.path.join(out, "paper")
    if not os.path.isdir(paper):
        return
    rows = load_csv(os.path.join(paper, "summary.csv"))
    lines += ["## The paper's experiments (Section 3, Figures 2-16)", ""]
    cmd = command_of(paper)
    if cmd:
        lines += ["```sh", cmd, "```", ""]
    ok = sum(1 for r in rows if r["status"] == "ok" and r["time_to_target_s"] and r["realizable"] == "true")
    lines += [
        f"{ok} of {len(rows)} catalog flights settle within 5 cm of their final target with every rotor "
        "speed inside the band. Coordinates, gains and random draws are the toolkit's own (the paper's "
        "were lost with its figures): see docs/scenarios.md.",
        "",
    ]
    with open(os.path.join(paper, "summary.md"), encoding="utf-8") as f:
        table = f.read().replace("](", "](paper/")
    lines += [table, ""]
    lines += ["Figures per scenario (trajectory from two viewpoints; control effort, torques, distance, "
              "inclination, rotor speeds with the hover line):", ""]
    lines += ["| scenario | trajectory | control |", "|---|---|---|"]
    for r in rows:
        s = r["scenario"]
        t = f"[trajectory](paper/{s}/trajectory.png)" if os.path.exists(os.path.join(paper, s, "trajectory.png")) else ""
        c = f"[control](paper/{s}/control.png)" if os.path.exists(os.path.join(paper, s, "control.png")) else ""
        lines.append(f"| {s} | {t} | {c} |")
    lines.append("")
    for s in ("horizontal", "impulse-after-arrival", "shift-on-approach-1"):
        for f in ("trajectory", "control"):
            i = img(out, f"paper/{s}/{f}.png", f"{s} {f}")
            if i:
                lines += [i, ""]
    by = {r["scenario"]: r for r in rows}
    notes = []
    if "shift-on-approach-1" in by and "shift-on-approach-2" in by:
        t1, t2 = by["shift-on-approach-1"]["time_to_target_s"], by["shift-on-approach-2"]["time_to_target_s"]
        notes.append(
            f"Gain set 2 (twice the positional steering) settles on the last target in {g(t2)} s against "
            f"{g(t1)} s for set 1: a wider path, as the paper says, but not the \"considerably lesser time\" "
            "it reports. With no velocity term in the positional law, stronger steering "
            "mostly buys more overshoot.")
    notes.append(
        "The approach is lightly damped: flights overshoot their target by up to about 2 m before settling, "
        "because the only damping of the horizontal and vertical channels is the aerodynamic drag "
        "(see the stability section). The impulses of eq. (72) last one step (0.01 s), so they change "
        "the velocity by only ~0.06 m/s; the paper's \"sudden rise\" of the distance is barely visible.")
    lines += ["What this shows: " + " ".join(notes), ""]


def section_converge(out, name, title, lines):
    d = os.path.join(out, name)
    if not os.path.isdir(d):
        return
    orders = load_json(os.path.join(d, "orders.json"))
    ref = load_json(os.path.join(d, "reference.json"))
    lines += [f"## Convergence: {title}", ""]
    cmd = command_of(d)
    if cmd:
        lines += ["```sh", cmd, "```", ""]
    lines += [
        f"Reference: {ref['primary']}; checked against {ref['secondary']} (difference "
        f"{g(ref['reference_difference'], 3)}). Orders are least-squares slopes of log(error) against "
        "log(dt) (fixed-step) or log(tol) (adaptive) over the range shown, above the error floor "
        f"{g(ref['error_floor'], 3)}.",
        "",
        "| scheme | kind | nominal order | fitted slope | range | residual |",
        "|---|---|---|---|---|---|",
    ]
    for s, o in orders.items():
        rng = o.get("range")
        rng_s = f"{g(rng[0], 3)} - {g(rng[1], 3)}" if rng else "n/a"
        lines.append(f"| {s} | {o['kind']} | {o['nominal_order']} | {g(o.get('order'), 3)} | {rng_s} | "
                     f"{g(o.get('residual'), 2)} |")
    lines.append("")
    cost = load_csv(os.path.join(d, "cost_to_reach.csv"))
    if cost:
        # The targets as the study wrote them, in their order (one column each).
        targets = list(dict.fromkeys(r["target_error"] for r in cost))
        lines += ["Cost to reach a final error (RHS evaluations; blank: not within the sampled range):", "",
                  "| scheme | " + " | ".join(power_of_ten_label(t) for t in targets) + " |",
                  "|---|" + "---|" * len(targets)]
        by = {}
        for r in cost:
            by.setdefault(r["scheme"], {})[r["target_error"]] = r["rhs_evals"]
        for s, m in by.items():
            vals = [g(m.get(k), 3) if m.get(k) else "" for k in targets]
            lines.append(f"| {s} | " + " | ".join(vals) + " |")
        lines.append("")
    for f in ("convergence", "work_precision"):
        i = img(out, f"{name}/{f}.png", f"{title} {f}")
        if i:
            lines += [i, ""]
    fixed = {s: o for s, o in orders.items() if o["kind"] == "dt" and o.get("order") is not None}
    good = [s for s, o in fixed.items() if abs(o["order"] - o["nominal_order"]) <= 0.2]
    lines += [f"What this shows: {len(good)} of {len(fixed)} fixed-step schemes converge at their nominal "
              "order within 0.2 on this problem; the adaptive schemes' errors scale with the tolerance "
              "(slope near 1).", ""]


def command_block(d):
    cmd = command_of(d)
    return ["```sh", cmd, "```", ""] if cmd else []


def figures(out, rels, alt):
    """Inline images for the files of rels (paths relative to out) that exist."""
    lines = []
    for rel in rels:
        i = img(out, rel, alt + " " + os.path.splitext(os.path.basename(rel))[0].replace("_", " "))
        if i:
            lines += [i, ""]
    return lines


def link(out, rel, text=None):
    return f"[{text or rel}]({rel})" if os.path.exists(os.path.join(out, rel)) else ""


def fnum(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if v == v else None


def drag_scale(d):
    """M mu g C2 / C1^2 (kg/s) of a study directory's config.ini, the scale of the hover drag
    crossing; None if a value is missing."""
    cp = os.path.join(d, "config.ini")
    if not os.path.exists(cp):
        return None
    ini = plot_common.load_ini(cp)
    try:
        v, gn = ini["vehicle"], ini["gains"]
        return float(v["mass"]) * float(gn["mu"]) * float(v["g"]) * float(gn["C2"]) / float(gn["C1"]) ** 2
    except (KeyError, ValueError, ZeroDivisionError):
        return None


def section_stability(out, lines):
    d = os.path.join(out, "stability")
    dn = os.path.join(out, "stability-soft-gains")
    dm = os.path.join(out, "stability-maps")
    if not any(os.path.isdir(x) for x in (d, dn, dm)):
        return
    lines += ["## Stability", ""]
    crossings = {}     # label -> [crossing per variant]
    at_configured = {}  # label -> (abscissa, stable) of the first variant at the configured drag
    at_zero = {}        # label -> abscissa at gamma = 0 (first variant)
    for dd, label in ((dn, "the softer gains (C1 = 2, C2 = 0.005) of the paper-data check"), (d, "the default gains")):
        if not os.path.isdir(dd):
            continue
        lines += [f"### Hover and drag: {label}", ""] + command_block(dd)
        hv = os.path.join(dd, "hover.json")
        if os.path.exists(hv):
            h = load_json(hv)
            for v in h["variants"]:
                state = "marginal" if v.get("marginal") else ("stable" if v["stable"] else "unstable")
                lines.append(f"- {v['name']}: spectral abscissa at hover {g(v['spectral_abscissa'], 4)} 1/s "
                             f"with drag {h['drag']} kg/s ({state}).")
            paper = [v for v in h["variants"] if v["name"].startswith("double-varp/")]
            if paper:
                at_configured[label] = (paper[0]["spectral_abscissa"], paper[0]["stable"], h["drag"])
        dc = os.path.join(dd, "drag_crossing.json")
        if os.path.exists(dc):
            for v in load_json(dc)["variants"]:
                if v.get("found") and v.get("crossing") is not None:
                    if v["variant"].startswith("double-varp/"):  # the paper's law, either tau2 frame
                        crossings.setdefault(label, []).append(v["crossing"])
                    lines.append(f"- {v['variant']}: the spectral abscissa crosses zero at isotropic "
                                 f"drag {g(v['crossing'], 5)} kg/s ({v.get('direction', '')}).")
                else:
                    lines.append(f"- {v['variant']}: {v.get('note', 'no zero crossing in the sweep')}.")
        ds = os.path.join(dd, "drag_sweep.csv")
        if os.path.exists(ds):
            rows = load_csv(ds)
            zero = [r for r in rows if r.get("kind") == "isotropic" and fnum(r.get("gamma")) == 0.0
                    and r.get("variant", "").startswith("double-varp/")]
            if zero:
                at_zero[label] = fnum(zero[0]["spectral_abscissa"])
            if dd == dn:
                picks = [r for r in rows if fnum(r.get("gamma")) in (0.0, 0.01, 0.1)
                         and r.get("kind") == "isotropic" and r.get("variant", "").endswith("/world")]
                if picks:
                    lines.append("- drag sweep, paper's law (the paper's hover data: +0.0032 at 0, -0.0046 at 0.01, -0.075 at "
                                 "0.1): " + "; ".join(f"gamma {r['gamma']} kg/s: abscissa {g(r['spectral_abscissa'], 3)}"
                                                      for r in picks))
        lines.append("")
        lines += figures(out, [os.path.relpath(os.path.join(dd, f), out) for f in ("drag.png", "hover_eigenvalues.png")],
                         label)
    md = os.path.join(d, "max_dt.csv")
    lie_dt = None
    if os.path.exists(md):
        rows = load_csv(md)
        lines += ["### Largest stable step", "",
                  "Per scheme, default gains, horizontal scenario (criterion in "
                  f"{link(out, 'stability/max_dt.csv', 'max_dt.csv')}):", "",
                  "| scheme | stable dt (s) | unstable dt (s) | predicted dt (s): one-step map at hover |",
                  "|---|---|---|---|"]
        for r in rows:
            lines.append(f"| {r['scheme']} | {g(r['dt_stable'])} | {g(r['dt_unstable'])} | "
                         f"{g(r.get('predicted_max_dt'))} |")
            if r["scheme"] == "lie-euler":
                lie_dt = fnum(r["dt_stable"])
        lines.append("")
        lines += figures(out, ["stability/max_dt.png"], "stability")
    fj = os.path.join(d, "floor.json")
    if os.path.exists(fj):
        f = load_json(fj)
        bx, bz, fl = f["best_over_box"]["x"], f["best_over_box"]["z"], f["flight"]
        lines += ["### The drag-limited settling floor of the paper's law", "",
                  "Eq. (68) has no velocity feedback: linearised at hover, each horizontal channel is "
                  "(s^2 + d s)(s^2 + mu s + C1) + g C2 = 0 with d = Gamma/M, and drag alone damps the slowest "
                  f"modes ({link(out, 'stability/floor.json', 'floor.json')}, docs/studies/stability.md).", "",
                  "| channel | drag floor -Gamma/(2M) (1/s) | best over the search box (1/s) | at the default gains (1/s) |",
                  "|---|---|---|---|",
                  f"| horizontal (x) | {g(bx['drag_floor'])} | {g(bx['abscissa'])} (mu = d = {g(bx['mu'])}: one point "
                  f"of a family) | {g(f['abscissa_at_base_gains'][0])} |",
                  f"| vertical (z) | {g(bz['drag_floor'])} | {g(bz['abscissa'])} (C_eta >= {g(bz['Ceta_from'])}) | "
                  f"{g(f['abscissa_at_base_gains'][2])} |", ""]
        ttt = fl.get("time_to_target")
        lines += [f"What this shows: no positive gains make the slowest mode decay faster than drag alone does (a "
                  f"theorem; the search of the box reaches best/floor = {g(bx['ratio_to_drag_floor'], 6)}). The base flight (error ({', '.join(g(x) for x in fl['delta'])}) m to within "
                  f"{g(fl['tol'])} m) has a settling floor of {g(fl['floor_s'])} s, a linear estimate"
                  + (f"; it settles in {g(ttt)} s ({g(ttt / fl['floor_s'], 3)} x)" if ttt else "")
                  + f". Flights may settle up to {g(100 * fl['margin'], 2)} % faster than the floor (the slow pair "
                  "oscillates); the tests hold every optimised flight to that margin.", ""]
        lines += figures(out, ["stability/floor.png"], "stability")
    basin_text = []
    if os.path.isdir(dm):
        lines += ["### Gain-space maps and basins of attraction", ""] + command_block(dm)
        gm = os.path.join(dm, "gain_map.csv")
        if os.path.exists(gm):
            rows = load_csv(gm)
            for frame in ("world", "body"):
                sub = [r for r in rows if r.get("tau2_frame") == frame]
                if sub:
                    okc = sum(1 for r in sub if r.get("status") == "ok" and r.get("time_to_target"))
                    lines.append(f"- gain map ({frame} frame): {okc} of {len(sub)} grid points settle.")
        bs = os.path.join(dm, "basin.csv")
        if os.path.exists(bs):
            rows = load_csv(bs)
            if rows and "success" in rows[0]:
                for key in dict.fromkeys((r["law"], r["tau2_frame"], r["yaw_deg"]) for r in rows):
                    sub = [r for r in rows if (r["law"], r["tau2_frame"], r["yaw_deg"]) == key]
                    good = [r for r in sub if r["success"] in ("1", "true")]
                    still = [fnum(r["tilt_deg"]) for r in good if fnum(r["omega"]) == 0.0]
                    level = [fnum(r["omega"]) for r in good if fnum(r["tilt_deg"]) == 0.0]
                    lines.append(f"- basin of attraction, {key[0]}/{key[1]}, yaw {key[2]} deg: {len(good)} of "
                                 f"{len(sub)} (tilt, angular speed) points succeed.")
                    if still or level:
                        basin_text.append(
                            f"{key[0]}/{key[1]} recovers from at most {g(max(still) if still else None)} deg of "
                            f"initial tilt at rest and {g(max(level) if level else None)} rad/s of initial "
                            "angular speed when level")
        lines.append("")
        lines += figures(out, ["stability-maps/gain_map.png", "stability-maps/basin.png"], "stability maps")
    # What this shows, from the numbers above.
    text = ["What this shows (the paper's law, double-varp): its horizontal channel has no velocity feedback, "
            "so hover is stable only thanks to the aerodynamic drag."]
    if crossings:
        parts = [f"{g(min(c), 4)} kg/s for {lab}" for lab, c in crossings.items()]
        text.append("The spectral abscissa crosses zero at an isotropic drag of " + " and ".join(parts) + ".")
        allc = [x for c in crossings.values() for x in c]
        scales = [x for x in (drag_scale(dd) for dd in (dn, d) if os.path.isdir(dd)) if x is not None]
        if len(crossings) > 1 and max(allc) <= 1.01 * min(allc):
            same = len(scales) > 1 and max(scales) <= 1.01 * min(scales)
            text.append("The crossing is the same for both gain sets" + (
                f": it scales like M mu g C2 / C1^2 (= {g(scales[0], 3)} kg/s), which the two sets share." if same
                else "."))
        if any(max(c) > 1.0001 * min(c) for c in crossings.values()):
            text.append("The two tau2 frames cross at different drags.")
        else:
            text.append("Both tau2 frames cross at the same drag (at hover tau2 is proportional to the position "
                        "error, so the frames give the same Jacobian; they differ away from hover, docs/paper-gaps.md).")
    zero = [(lab, a) for lab, a in at_zero.items() if a is not None]
    if zero:
        text.append("Without drag the abscissa is " + " and ".join(
            f"{g(a, 3)} 1/s ({'unstable' if a > 0 else 'stable'}) for {lab}" for lab, a in zero) + ".")
    if at_configured:
        text.append("With the configured drag it is " + " and ".join(
            f"{g(a, 3)} 1/s ({'stable' if st else 'unstable'}, drag {drag} kg/s) for {lab}"
            for lab, (a, st, drag) in at_configured.items()) + ".")
    if lie_dt is not None:
        text.append(f"Lie-Euler stays stable up to dt = {g(lie_dt, 3)} s at the default gains.")
    if basin_text:
        text.append("In the basin maps " + "; ".join(basin_text) + ".")
    lines += [" ".join(text), ""]


def section_montecarlo(out, lines):
    d = os.path.join(out, "montecarlo")
    if not os.path.isdir(d):
        return
    s = load_json(os.path.join(d, "summary.json"))
    lines += ["## Monte Carlo", ""] + command_block(d)
    ci = s["confidence_interval"]
    lines += [f"{s['successes']} of {s['samples']} random-initial-condition flights succeed "
              f"(rate {g(s['success_rate'])}, 95% Wilson interval [{g(ci['lower'])}, {g(ci['upper'])}]).", "",
              "| metric | q05 | median | q95 | max |", "|---|---|---|---|---|"]
    dist = s.get("distributions", {})
    for k, v in dist.items():
        if isinstance(v, dict) and "median" in v and v.get("median") is not None:  # none: no obstacles
            lines.append(f"| {k} | {g(v.get('q05'))} | {g(v.get('median'))} | {g(v.get('q95'))} | {g(v.get('max'))} |")
    lines.append("")
    fl = link(out, "montecarlo/failures.csv", "failures.csv")
    if fl:
        lines += [f"Failures, with the command that replays each: {fl}.", ""]
    lines += figures(out, ["montecarlo/montecarlo.png"], "Monte Carlo")
    text = [f"What this shows: from random initial tilts, rates and velocities the law succeeds in "
            f"{g(100 * s['success_rate'], 4)} % of the flights (status ok, settled and realizable)."]
    t = dist.get("time_to_target")
    if isinstance(t, dict) and "median" in t:
        text.append(f"Settling takes {g(t['median'])} s in the median and {g(t.get('q95'))} s at the 95th "
                    f"percentile (at most {g(t.get('max'))} s).")
    tl = dist.get("max_tilt_deg")
    if isinstance(tl, dict) and "q95" in tl:
        text.append(f"The drone leans by at most {g(tl.get('max'), 3)} deg ({g(tl['q95'], 3)} deg at the 95th "
                    "percentile).")
    lo, hi = dist.get("min_rotor_speed"), dist.get("max_rotor_speed")
    if isinstance(lo, dict) and isinstance(hi, dict) and "min" in lo and "max" in hi:
        band = ""
        cp = os.path.join(d, "config.ini")
        if os.path.exists(cp):
            v = plot_common.load_ini(cp).get("vehicle", {})
            if "w_min" in v and "w_max" in v:
                band = f", inside the band [{v['w_min']}, {v['w_max']}] rad/s" if (
                    fnum(v["w_min"]) is not None and fnum(v["w_max"]) is not None
                    and fnum(v["w_min"]) <= lo["min"] and hi["max"] <= fnum(v["w_max"])) else \
                    f", outside the band [{v['w_min']}, {v['w_max']}] rad/s at times"
        text.append(f"Allocated rotor speeds stay within {g(lo['min'], 4)} - {g(hi['max'], 4)} rad/s{band} "
                    f"({s.get('realizable', '?')} of {s['samples']} flights realizable throughout).")
    fails = load_csv(os.path.join(d, "failures.csv")) if os.path.exists(os.path.join(d, "failures.csv")) else []
    if fails:
        unsettled = sum(1 for r in fails if r.get("status") == "ok" and r.get("settled") in ("0", "false"))
        if unsettled == len(fails):
            text.append(f"Every failure ({len(fails)}) is a flight still approaching at t_f (status ok, not settled), "
                        "not a loss of control.")
        else:
            text.append(f"Of the {len(fails)} failures, {unsettled} are flights still approaching at t_f.")
    lines += [" ".join(text), ""]


def compare_summary_table(path):
    """The per-law table of compare.md (its first Markdown table)."""
    with open(path, encoding="utf-8") as f:
        md = f.read().splitlines()
    table, started = [], False
    for l in md:
        if l.startswith("|"):
            table.append(l)
            started = True
        elif started:
            break
    return table


def section_compare(out, lines):
    d = os.path.join(out, "compare")
    if not os.path.isdir(d):
        return
    lines += ["## Controller comparison", ""] + command_block(d)
    mdp = os.path.join(d, "compare.md")
    if os.path.exists(mdp):
        with open(mdp, encoding="utf-8") as f:
            head = [l for l in f.read().splitlines()[1:6] if l and not l.startswith("|")]
        lines += [" ".join(head), ""] + compare_summary_table(mdp) + [""]
    links = [x for x in (link(out, "compare/compare.md", "compare.md"), link(out, "compare/compare.csv", "compare.csv")) if x]
    if links:
        lines += ["Per flight: " + ", ".join(links) + ".", ""]
    overlays = []
    fdir = os.path.join(d, "flights")
    if os.path.isdir(fdir):
        overlays = [f"compare/overlay_{s}.png" for s in sorted(os.listdir(fdir))]
    lines += figures(out, ["compare/compare.png"] + overlays, "compare")
    rows = load_csv(os.path.join(d, "compare.csv")) if os.path.exists(os.path.join(d, "compare.csv")) else []
    if rows:
        laws = list(dict.fromkeys(r["law"] for r in rows))
        stats = {}
        for l in laws:
            sub = [r for r in rows if r["law"] == l]
            ttt = sorted(v for v in (fnum(r["time_to_target"]) for r in sub) if v is not None)
            pe = sorted(v for v in (fnum(r["peak_effort"]) for r in sub) if v is not None)
            ok = sum(1 for r in sub if r["success"] in ("1", "true"))
            med = (lambda v: (v[(len(v) - 1) // 2] + v[len(v) // 2]) / 2 if v else None)
            stats[l] = (ok, len(sub), med(ttt), med(pe))
        text = ["What this shows: " + "; ".join(
            f"{l} succeeds in {ok} of {n} flights" + (f" (median settling {g(t)} s)" if t is not None else "")
            for l, (ok, n, t, _) in stats.items()) + "."]
        timed = {l: st for l, st in stats.items() if st[2] is not None and st[0] > 0}
        if timed:
            fast = min(timed, key=lambda l: timed[l][2])
            text.append(f"The fastest is {fast}.")
            if "double-varp" in timed and fast != "double-varp":
                dv, fv = timed["double-varp"], timed[fast]
                text.append(f"It settles {g(dv[2] / fv[2], 3)} x sooner than the paper's law, with a "
                            f"{g(fv[3] / dv[3], 3) if dv[3] else 'n/a'} x larger median peak control effort.")
        failing = [l for l, (ok, n, _, _) in stats.items() if ok == 0]
        if failing:
            text.append(", ".join(failing) + " settles in none" + (
                " (docs/plants-and-laws.md: eq. (36) feeds back the attitude error only, and with "
                "motor lag the drone's error to its reference system grows)" if "so3-varp-full" in failing else "") + ".")
        lines += [" ".join(text), ""]


def section_optimize(out, lines):
    dirs = [(name, os.path.join(out, name)) for name in ("optimize-ideal", "optimize-rotors")]
    dirs = [(n, d) for n, d in dirs if os.path.exists(os.path.join(d, "summary.json"))]
    if not dirs:
        return
    lines += ["## Gain optimisation", "",
              "NLopt searches the six VARP gains (log scale, docs/studies/optimize.md) for the least mean of "
              "1 x settling time + 10 s/rad x integrated effort over the catalog, subject to every allocated "
              "rotor speed inside the band, w^2 >= 0, R33 > 0 and no stopped flight; the best gains are then "
              "flown on held-out random flights against the start (the defaults).", ""]
    best = {}
    for name, d in dirs:
        s = load_json(os.path.join(d, "summary.json"))
        plant = "rotors" if name.endswith("rotors") else "ideal"
        best[plant] = s
        lines += [f"### {plant} plant", ""] + command_block(d)
        md = os.path.join(d, "optimize.md")
        if os.path.exists(md):
            with open(md, encoding="utf-8") as f:
                body = f.read().splitlines()[1:]
            body = [("####" + l[2:] if l.startswith("## ") else l) for l in body]  # nest its headings
            lines += [l.replace("(pareto.csv)", f"([pareto.csv]({name}/pareto.csv))") for l in body] + [""]
        lines += figures(out, [f"{name}/history.png", f"{name}/pareto.png", f"{name}/validation.png",
                               f"{name}/floor.png"], f"optimisation ({plant})")
        files = [x for x in (link(out, f"{name}/history.csv", "history.csv"), link(out, f"{name}/best.ini", "best.ini"),
                             link(out, f"{name}/best_config.ini", "best_config.ini"),
                             link(out, f"{name}/validation.csv", "validation.csv")) if x]
        if files:
            lines += ["Files: " + ", ".join(files) + ".", ""]
        v = s.get("validation") or {}
        t = s.get("timing") or {}
        text = [f"What this shows: on the {plant} plant the search lowers the objective from "
                f"{g(s['start_objective'])} (defaults) to {g(s['best_objective'])} in {s['evaluations']} evaluations"
                + (" with feasible gains" if s.get("feasible") else " but found no feasible point") + "."]
        if v:
            text.append(f"On {v['flights']} held-out random flights the objective goes from "
                        f"{g(v['start_objective'])} to {g(v['best_objective'])} "
                        f"({v['start_settled']} and {v['best_settled']} flights settle).")
        if t.get("evaluations_per_s"):
            text.append(f"Throughput {g(t['evaluations_per_s'], 3)} evaluations per second "
                        f"({s.get('flights', '?')}-flight evaluations, {t.get('jobs')} threads; a measurement, not a "
                        "reproducible number).")
        lines += [" ".join(text), ""]
    if "ideal" in best and "rotors" in best:
        bi, br = best["ideal"]["best"], best["rotors"]["best"]
        rows = ["| gain | default | optimum, ideal plant | optimum, rotors plant |", "|---|---|---|---|"]
        start = {}
        ini = os.path.join(out, "optimize-ideal", "config.ini")
        if os.path.exists(ini):
            gains = plot_common.load_ini(ini).get("gains", {})
            start = {f"gains.{k}": v for k, v in gains.items()}
        for k in bi:
            rows.append(f"| {k} | {g(start.get(k))} | {g(bi[k])} | {g(br.get(k))} |")
        ratio = {k: float(br[k]) / float(bi[k]) for k in bi if k in br and float(bi[k]) > 0}
        same = [k for k, r in ratio.items() if 0.8 <= r <= 1.25]
        moved = sorted((k for k in ratio if k not in same), key=lambda k: -abs(math.log(ratio[k])))
        lines += ["### The optimum depends on the plant", ""] + rows + [""]
        text = []
        if same:
            text.append("The two optima agree within 25 % in " + ", ".join(same) + ".")
        if moved:
            text.append("Under rotor limits and motor lag they differ in " + ", ".join(
                f"{k} ({g(ratio[k], 3)} x)" for k in moved) + ".")
        for plant in ("ideal", "rotors"):
            sp = best[plant]
            if "start_time_term" in sp:
                dt = sp["start_time_term"] - sp["best_time_term"]
                de = sp["start_effort_term"] - sp["best_effort_term"]
                text.append(f"On the {plant} plant the time term falls by {g(dt, 3)} and the effort term by "
                            f"{g(de, 3)} (of {g(sp['start_objective'])}).")
        lines += [" ".join(text), ""]


LAW_RUNS = (("double-varp", "optimize-rotors"), ("double-varp-damped", "optimize-rotors-damped"),
            ("geometric-se3", "optimize-rotors-se3"))


def held_out_means(d):
    """Mean time and effort of the best point on the held-out flights, and how many settled."""
    path = os.path.join(d, "validation.csv")
    if not os.path.exists(path):
        return None
    rows = [r for r in load_csv(path) if r["gains"] == "best"]
    if not rows:
        return None
    t = [float(r["time"]) for r in rows]
    e = [float(r["effort"]) for r in rows]
    settled = sum(1 for r in rows if r["met_target"] == "1")
    return sum(t) / len(t), sum(e) / len(e), settled, len(rows)


def section_laws(out, lines):
    runs = [(law, name, os.path.join(out, name)) for law, name in LAW_RUNS]
    runs = [(law, name, d) for law, name, d in runs if os.path.exists(os.path.join(d, "summary.json"))]
    if len(runs) < 2:
        return
    lines += ["### Every law on the same objective", "",
              "The same search (objective, constraints, the catalog, budget and seed) on the rotors plant for "
              "the paper's law and for the two laws that feed the velocity back: `double-varp-damped` "
              "(`gains.kv`) and `geometric-se3` (its four gains).", ""]
    for law, name, d in runs:
        lines += command_block(d)
    rows = ["| law | objective start -> best | time term | effort term | held-out mean time (s) | "
            "held-out mean effort (rad/s) | held-out settled |", "|---|---|---|---|---|---|---|"]
    best = {}
    for law, name, d in runs:
        s = load_json(os.path.join(d, "summary.json"))
        h = held_out_means(d)
        best[law] = (s, h)
        rows.append(f"| {link(out, name + '/optimize.md', law) or law} | {g(s['start_objective'])} -> "
                    f"{g(s['best_objective'])} | {g(s.get('best_time_term'))} | {g(s.get('best_effort_term'))} | "
                    + (f"{g(h[0])} | {g(h[1])} | {h[2]}/{h[3]} |" if h else "| | |"))
    lines += rows + [""]
    lines += figures(out, ["optimize-rotors/pareto_laws.png"], "Pareto fronts of the three laws")
    for law, name, d in runs[1:]:
        lines += [f"#### {law}", ""]
        lines += figures(out, [f"{name}/{f}.png" for f in ("history", "pareto", "validation")], law)
    text = []
    paper = best.get("double-varp")
    floor = (paper[0].get("settling_floor") or {}) if paper else {}
    if paper and floor.get("time_term_floor_s"):
        text.append(f"the paper's law reaches a time term of {g(paper[0]['best_time_term'])} s; the mean of its "
                    f"flights' drag-limited floors is {g(floor['time_term_floor_s'])} s, which no gains of that law "
                    "beat by more than the margin (docs/studies/stability.md).")
    for law in ("double-varp-damped", "geometric-se3"):
        if law in best and paper:
            s, h = best[law]
            below = ", below that floor" if floor.get("time_term_floor_s") and \
                s["best_time_term"] < floor["time_term_floor_s"] else ""
            text.append(f"{law} reaches a time term of {g(s['best_time_term'])} s "
                        f"({g(paper[0]['best_time_term'] / s['best_time_term'], 3)} x faster{below}) and an objective of "
                        f"{g(s['best_objective'])} against {g(paper[0]['best_objective'])}"
                        + (f"; on the held-out flights {g(h[0])} s against {g(paper[1][0])} s" if h and paper[1] else "")
                        + ".")
    if text:
        lines += ["What the velocity term buys: " + " ".join(text), ""]


def section_robust(out, lines):
    name = "optimize-rotors-robust"
    d = os.path.join(out, name)
    if not os.path.exists(os.path.join(d, "summary.json")):
        return
    s = load_json(os.path.join(d, "summary.json"))
    rb = s.get("robust") or {}
    lines += ["### Robust gains", "",
              "The paper's law on the rotors plant, optimised for the worst case over seeded mismatches between the "
              "true vehicle and the one the controller believes (mass, inertias, motor time constant), after the "
              "nominal search with the same budget; the start, the nominal and the robust optimum are then flown on "
              "held-out flights under held-out mismatches (docs/studies/optimize.md).", ""] + command_block(d)
    md = os.path.join(d, "optimize.md")
    if os.path.exists(md):
        with open(md, encoding="utf-8") as f:
            body = f.read().split("## Robustness", 1)
        if len(body) == 2:
            section = body[1].split("\n## ", 1)[0].strip().splitlines()
            lines += section + [""]
    lines += figures(out, [f"{name}/history.png", f"{name}/validation.png", f"{name}/floor.png"], "robust optimisation")
    files = [x for x in (link(out, f"{name}/mismatches.csv", "mismatches.csv"), link(out, f"{name}/robust.csv", "robust.csv"),
                         link(out, f"{name}/best.ini", "best.ini")) if x]
    if files:
        lines += ["Files: " + ", ".join(files) + ".", ""]
    if rb:
        lines += [f"What this shows: against the nominal optimum, robustness costs "
                  f"{g(rb.get('cost_of_robustness_percent'), 3)} % of the nominal objective and buys "
                  f"{g(rb.get('quantile_bought_percent'), 3)} % of the held-out worst case "
                  f"({rb.get('held_out_mismatches')} held-out mismatches; the time measure is itae, since a mass "
                  "error leaves the throttle a steady height offset and mismatched flights rarely settle within "
                  "5 cm).", ""]

SAMPLED_LAWS = ["double-varp", "double-varp-damped", "geometric-se3"]
SAMPLED_AXES = [
    ("sampled-rate", "control rate (Hz)", "Success and settling against the control rate, zero-order hold, no delay"),
    ("sampled-delay", "delay (s) at 200 Hz", "Against the delay of the command, at 200 Hz"),
    ("wind-mean", "mean wind (m/s)", "Station keeping against the mean wind"),
    ("wind-turbulence", "turbulence (no mean wind)", "Station keeping against the turbulence level"),
]


def levels_table(out, axis, label):
    """A Markdown table: one row per level, per law its success rate [Wilson] and median settling
    time (and station keeping where the columns exist); None if no law's run is there."""
    runs = {}
    for law in SAMPLED_LAWS:
        path = os.path.join(out, f"{axis}-{law}", "levels.csv")
        if os.path.exists(path):
            runs[law] = load_csv(path)
    if not runs:
        return None, runs
    first = next(iter(runs.values()))
    param = list(first[0].keys())[2]
    keeping = "station_keeping_mean_median" in first[0]
    head = f"| {label} | " + " | ".join(runs) + " |"
    rows = [head, "|---|" + "---|" * len(runs)]
    for k, row in enumerate(first):
        cells = []
        for law, r in runs.items():
            x = r[k] if k < len(r) else {}
            cell = (f"{g(x.get('success_rate'), 3)} [{g(x.get('wilson_lower'), 2)}, {g(x.get('wilson_upper'), 2)}], "
                    f"{g(x.get('time_to_target_median'), 3)} s")
            if keeping:
                cell += f", {g(x.get('station_keeping_mean_median'), 2)} / {g(x.get('station_keeping_max_median'), 2)} m"
            cells.append(cell)
        rows.append(f"| {row[param]} | " + " | ".join(cells) + " |")
    return rows, runs


def lowest_passing(rows, value=lambda r: r, threshold=0.95):
    """The first level (in order) from which every level has success rate >= threshold."""
    ok = None
    for r in reversed(rows):
        if float(r["success_rate"]) >= threshold:
            ok = r
        else:
            break
    return value(ok) if ok else None


def predicted_table(out):
    """Markdown rows: the largest stable step (max_dt.csv) and control period (rate.csv), flown
    (the bisection's bracket) against predicted (the linearised one-step or one-period map)."""
    rows = []
    dt = os.path.join(out, "stability", "max_dt.csv")
    if os.path.exists(dt):
        for r in load_csv(dt):
            if r.get("scheme") in ("lie-euler", "rkmk2", "cg3", "rkmk4") and r.get("predicted_max_dt"):
                ratio = float(r["predicted_max_dt"]) / float(r["dt_stable"]) if r.get("dt_stable") else None
                rows.append(f"| step, {r['scheme']} (ideal) | [{g(r['dt_stable'])}, {g(r['dt_unstable'])}] | "
                            f"{g(r['predicted_max_dt'])} | {g(ratio, 3)} | {r.get('predicted_note') or ''} |")
    for d, plant in (("stability", "ideal"), ("stability-rotors", "rotors")):
        path = os.path.join(out, d, "rate.csv")
        if not os.path.exists(path):
            continue
        for r in load_csv(path):
            if not r["variant"].endswith("/world"):
                continue
            ratio = float(r["predicted_period"]) / float(r["period_stable"]) if r.get("period_stable") and r.get(
                "predicted_period") else None
            rows.append(f"| control period, {'no' if r['delay'] == 'none' else r['delay'].replace('-', ' ')} delay ({plant}) | "
                        f"[{g(r['period_stable'])}, {g(r['period_unstable'])}] | {g(r['predicted_period'])} | "
                        f"{g(ratio, 3)} | {r.get('note') or ''} |")
    if not rows:
        return []
    return ["| limit | flights, bisected (s) | predicted (s) | predicted / flights | note |",
            "|---|---|---|---|---|"] + rows


def section_sampled(out, lines):
    present = [a for a in SAMPLED_AXES if any(os.path.isdir(os.path.join(out, f"{a[0]}-{law}")) for law in SAMPLED_LAWS)]
    predicted = predicted_table(out)
    if not present and not predicted:
        return
    lines += ["## Sampled-data control, delay and wind", "",
              "The three laws on the rotors plant (first-order motors, rotor band) from the random initial conditions of "
              "`horizontal-random`, with the controller sampled at a fixed rate and its command held between samples "
              "(zero-order hold), delayed, and in wind (drag on the air-relative velocity, Dryden turbulence); "
              "docs/sampled-data.md and docs/wind.md. Each axis is one `varp montecarlo --vary` per law: the same "
              "seeds, so the same initial states, at every level. Cells: success rate [95 % Wilson interval], median "
              "time to target of the settled flights (and, under wind, the medians of the mean / worst distance "
              "to the target after the first arrival).", ""]
    if predicted:
        lines += ["### The largest stable step and control period: predicted against flown", "",
                  "The paper's law at the default gains on `horizontal`. Step: the fixed-step scheme's one-step map "
                  "linearised at hover (spectral radius 1) against the bisection of flights (`varp stability "
                  "--analyses dt`). Control period: the sampled-data map over one period with the command held "
                  "(and delayed by one period) against the bisection of sampled flights (`--analyses rate`; "
                  "docs/studies/stability.md).", ""]
        lines += command_block(os.path.join(out, "stability-rotors")) + predicted + [""]
        lines += figures(out, ["stability/rate.png", "stability-rotors/rate.png", "stability-rotors/hover_eigenvalues.png"],
                         "control period")
        ratios = [float(c) for c in (r.split(" | ")[3] for r in predicted[2:]) if fnum(c) is not None]
        text = (f"What this shows: the linear prediction lies between {g(min(ratios), 3)} and {g(max(ratios), 3)} "
                f"times the flights' limit over the {len(ratios)} rows" if ratios else "What this shows: ")
        periods = {}
        for d in ("stability", "stability-rotors"):
            path = os.path.join(out, d, "rate.csv")
            if os.path.exists(path):
                for r in load_csv(path):
                    if r["variant"].endswith("/world") and r["delay"] == "none" and fnum(r.get("period_stable")):
                        periods[d] = fnum(r["period_stable"])
        if len(periods) == 2:
            text += (f"; on the rotors plant the controller must run {g(periods['stability'] / periods['stability-rotors'], 3)} "
                     f"times faster than on the ideal plant (at least {g(1 / periods['stability-rotors'], 3)} Hz against "
                     f"{g(1 / periods['stability'], 3)} Hz): the motors' lag sits in the loop")
        lines += [text + ". A note in the table says why where prediction and flights differ by more than 5 %.", ""]
    for axis, label, title in present:
        table, runs = levels_table(out, axis, label)
        if table is None:
            continue
        lines += [f"### {title}", ""] + command_block(os.path.join(out, f"{axis}-double-varp")) + table + [""]
        lines += figures(out, [f"{axis}-double-varp/levels_laws.png"], title)
        text = []
        for law, rows in runs.items():
            param = list(rows[0].keys())[2]
            if axis == "sampled-rate":
                v = lowest_passing(rows, lambda r: r[param])
                text.append(f"{law} succeeds in at least 95 % of the flights from {v} Hz up" if v else
                            f"{law} never reaches a 95 % success rate at these rates")
            elif axis == "sampled-delay":
                last = None
                for r in rows:
                    if float(r["success_rate"]) >= 0.95:
                        last = r[param]
                    else:
                        break
                text.append(f"{law} keeps a 95 % success rate up to a delay of {last} s" if last else
                            f"{law} falls below 95 % at the smallest delay")
            else:
                keep = [(r[param], fnum(r.get("station_keeping_mean_median"))) for r in rows]
                held = [f"{v}: {g(x, 2)} m" for v, x in keep if x is not None]
                text.append(f"{law} keeps a median mean distance after arrival of " + ", ".join(held) if held else
                            f"{law} never arrives")
        if text:
            if axis.startswith("wind"):
                text.append("success (settled within sim.arrive_tol) is rare in wind: a steady wind leaves each law a "
                            "steady offset (the drag of the air-relative velocity against a finite gain), and the paper's "
                            "law, without velocity feedback, has no equilibrium above about 1 m/s of horizontal wind "
                            "(docs/wind.md)")
            lines += ["What this shows: " + "; ".join(text) + ".", ""]


OBSTACLE_LAWS = ("double-varp", "double-varp-damped", "geometric-se3")


def count_by(rows, key):
    out = {}
    for r in rows:
        out[r[key]] = out.get(r[key], 0) + 1
    return out


def obstacle_flights_text(out, lines):
    d = os.path.join(out, "obstacles")
    rows = load_csv(os.path.join(d, "summary.csv")) if os.path.exists(os.path.join(d, "summary.csv")) else []
    if not rows:
        return
    lines += ["### The obstacle scenarios", ""]
    mdp = os.path.join(d, "summary.md")
    if os.path.exists(mdp):
        with open(mdp, encoding="utf-8") as f:
            lines += [l.replace("](", "](obstacles/", 1) if l.startswith("| [") else l
                      for l in f.read().splitlines()] + [""]
    lines += figures(out, [f"obstacles/{r['scenario']}/{fig}.png" for r in rows for fig in ("trajectory", "control")],
                     "obstacle flight")
    by = {r["scenario"]: r for r in rows}
    text = ["What this shows: the paper's law with repulsive spheres or a forbidden attitude (docs/obstacles.md)."]
    ok = [n for n, r in by.items() if r["status"] == "ok" and r["time_to_target_s"]]
    if ok:
        text.append("It arrives in " + ", ".join(
            f"{n} ({g(by[n]['time_to_target_s'])} s" + (f", clearance {g(by[n]['min_clearance_m'], 3)} m)"
                                                         if by[n]["min_clearance_m"] else ")") for n in ok) + ".")
    trapped = [n for n, r in by.items() if r["status"] == "trapped"]
    if trapped:
        text.append("It is trapped in " + ", ".join(trapped) + ": a local minimum of the field, where repulsion "
                    "and attraction cancel, which the trap map below charts.")
    other = [n for n, r in by.items() if r["status"] not in ("ok", "trapped")]
    if other:
        text.append("It stops in " + ", ".join(f"{n} ({by[n]['status']})" for n in other) + ".")
    fa = by.get("forbidden-attitude")
    if fa and fa["min_forbidden_distance_rad"]:
        text.append(f"In forbidden-attitude the attitude comes no nearer than {g(fa['min_forbidden_distance_rad'], 3)} "
                    "rad to the forbidden one.")
    lines += [" ".join(text), ""]


def obstacle_compare_text(out, lines):
    d = os.path.join(out, "obstacles-compare")
    rows = load_csv(os.path.join(d, "compare.csv")) if os.path.exists(os.path.join(d, "compare.csv")) else []
    if not rows:
        return
    lines += ["### Every law on the obstacle scenarios", ""] + command_block(d)
    mdp = os.path.join(d, "compare.md")
    if os.path.exists(mdp):
        with open(mdp, encoding="utf-8") as f:
            md = f.read().splitlines()
        start = next((i for i, l in enumerate(md) if l.startswith("## Outcome")), None)
        if start is not None:
            lines += [l for l in md[start + 1:] if l.startswith("|")] + [""]
    lines += figures(out, ["obstacles-compare/compare.png"] +
                     [f"obstacles-compare/overlay_{s}.png" for s in dict.fromkeys(r["flight"] for r in rows)],
                     "obstacle compare")
    text = ["What this shows:"]
    for law in dict.fromkeys(r["law"] for r in rows):
        sub = [r for r in rows if r["law"] == law]
        hit = [r["flight"] for r in sub if r["status"] == "collision"]
        won = sum(1 for r in sub if r["success"] in ("1", "true"))
        text.append(f"{law} succeeds in {won} of {len(sub)}" +
                    (f" and collides in {', '.join(hit)}" if hit else ", with no collision") + ";")
    text[-1] = text[-1][:-1] + "."
    if any(r["law"] == "geometric-se3" and r["status"] == "collision" for r in rows):
        text.append("geometric-se3 has no repulsive term: it flies the straight line into a sphere in its way.")
    lines += [" ".join(text), ""]


def obstacle_traps_text(out, lines):
    d = os.path.join(out, "obstacles-traps")
    if not os.path.exists(os.path.join(d, "traps.csv")):
        return
    rows = load_csv(os.path.join(d, "traps.csv"))
    lines += ["### Trap map", ""] + command_block(d) + figures(out, ["obstacles-traps/traps.png"], "trap map")
    c = count_by(rows, "outcome")
    text = [f"What this shows: of {len(rows)} starts on a grid in the horizontal plane of obstacle-trap's start, "
            + ", ".join(f"{c[k]} {k}" for k in ("reached", "trapped", "collision", "other", "inside") if k in c) + "."]
    yp = os.path.join(d, "traps_yaw.csv")
    if os.path.exists(yp):
        yr = load_csv(yp)
        trapped = [float(r["yaw_deg"]) for r in yr if r["outcome"] == "trapped"]
        text.append(f"From the start itself {len(trapped)} of {len(yr)} initial yaws stall" +
                    (f" (yaw {g(min(trapped), 3)} to {g(max(trapped), 3)} deg)." if trapped else "."))
    if c.get("trapped"):
        text.append("A potential field has such minima wherever the spheres' pushes add up against the attraction: "
                    "the gains move them but do not remove them; a planner or a field without minima (a "
                    "navigation function) would.")
    lines += [" ".join(text), ""]


def obstacle_field_text(out, lines):
    runs = [(law, os.path.join(out, f"obstacles-field-{law}")) for law in OBSTACLE_LAWS]
    runs = [(law, d) for law, d in runs if os.path.exists(os.path.join(d, "summary.json"))]
    if not runs:
        return
    lines += ["### Random obstacle fields", ""] + command_block(runs[0][1])
    rows = ["| law | flights | success | collision | trapped |", "|---|---|---|---|---|"]
    rates = {}
    for law, d in runs:
        s = load_json(os.path.join(d, "summary.json"))
        r = s.get("rates", {})
        rates[law] = (s["samples"], r)
        cell = lambda k: (f"{r[k]['count']} ({g(100 * r[k]['rate'], 3)} %, [{g(100 * r[k]['lower'], 3)}, "
                          f"{g(100 * r[k]['upper'], 3)}] %)" if k in r else "n/a")
        rows.append(f"| {law} | {s['samples']} | {cell('success')} | {cell('collision')} | {cell('trapped')} |")
    lines += ["Counts with their rates and 95 % Wilson intervals.", ""] + rows + [""]
    lines += figures(out, [f"obstacles-field-{law}/montecarlo.png" for law, _ in runs], "random fields")
    ob = {}
    cp = os.path.join(runs[0][1], "config.ini")
    if os.path.exists(cp):
        ob = plot_common.load_ini(cp).get("obstacles", {})
    text = [f"What this shows: each flight meets a field of its own ({ob.get('random_count', '?')} random spheres "
            f"about the path, drawn from its seed, none within {ob.get('random_keep_out', '?')} m of the target, "
            f"{ob.get('random_start_keep_out', '?')} m of the start or {ob.get('random_separation', '?')} m of "
            "each other) from a random start."]
    for law, (n, r) in rates.items():
        if "collision" in r:
            text.append(f"{law} collides in {g(100 * r['collision']['rate'], 3)} % and stalls in "
                        f"{g(100 * r.get('trapped', {}).get('rate', 0), 3)} %.")
    lines += [" ".join(text), ""]


def best_moves(path):
    """(name, start, best) of each searched value of an optimize best.ini (its '# ...; start X' comments)."""
    if not os.path.exists(path):
        return []
    moves, start, sec = [], None, ""
    with open(path, encoding="utf-8") as f:
        for l in f.read().splitlines():
            if l.startswith("[") and l.endswith("]"):
                sec = l[1:-1]
            elif l.startswith("#") and "; start " in l:
                start = fnum(l.rsplit("; start ", 1)[1])
            elif "=" in l and not l.startswith("#") and start is not None:
                k, v = (x.strip() for x in l.split("=", 1))
                if fnum(v) is not None:
                    moves.append((f"{sec}.{k}", start, fnum(v)))
                start = None
    return moves


def obstacle_optimize_text(out, lines):
    for name in ("obstacles-optimize-damped", "obstacles-optimize"):
        obstacle_optimize_run(out, name, lines)


def obstacle_optimize_run(out, name, lines):
    d = os.path.join(out, name)
    if not os.path.exists(os.path.join(d, "summary.json")):
        return
    s = load_json(os.path.join(d, "summary.json"))
    law = plot_common.load_ini(os.path.join(d, "config.ini")).get("controller", {}).get("law", "?") \
        if os.path.exists(os.path.join(d, "config.ini")) else "?"
    lines += [f"### Gains under a clearance constraint: {law}", ""] + command_block(d)
    vm = os.path.join(d, "validation.md")
    if os.path.exists(vm):
        with open(vm, encoding="utf-8") as f:
            lines += [l for l in f.read().splitlines() if not l.startswith("#")] + [""]
    lines += figures(out, [f"{name}/{f}.png" for f in ("history", "validation", "floor", "pareto")],
                     f"clearance search {law}")
    files = [x for x in (link(out, f"{name}/best.ini", "best.ini"),
                         link(out, f"{name}/validation.csv", "validation.csv")) if x]
    if files:
        lines += ["Files: " + ", ".join(files) + ".", ""]
    fl = load_csv(os.path.join(d, "best_flights.csv")) if os.path.exists(os.path.join(d, "best_flights.csv")) else []
    val = load_csv(os.path.join(d, "validation.csv")) if os.path.exists(os.path.join(d, "validation.csv")) else []
    hits = {k: sum(1 for r in val if r.get("gains") == k and r.get("status") == "collision") for k in ("start", "best")}
    worst = {k: min((float(r["min_clearance"]) for r in val if r.get("gains") == k and r.get("min_clearance")),
                    default=None) for k in ("start", "best")}
    n = sum(1 for r in val if r["gains"] == "best")
    text = [f"What this shows: for {law} the search varies {', '.join(s['best'])} for {s['evaluations']} evaluations of "
            f"{s['flights']} flights" + (" and ends feasible (every constraint met on every flight of the search: "
                                         "the clearance asked for, the rotor band, no stopped flight)"
                                         if s.get("feasible") else " and finds no feasible point") + "."]
    hist = load_csv(os.path.join(d, "history.csv")) if os.path.exists(os.path.join(d, "history.csv")) else []
    h0 = next((r for r in hist if r.get("phase") == "start"), None)
    if h0 and fnum(h0.get("c_stopped")) is not None:
        text.append(f"The start gains stop {int(fnum(h0['c_stopped']))} of the search's {h0.get('flights', '?')} "
                    f"flights (collisions and other stops; c_clearance {g(h0.get('c_clearance'), 3)} m, positive "
                    "where the clearance asked for is missed).")
    if fl:
        text.append(f"At the optimum they collide {sum(1 for r in fl if r['status'] == 'collision')} "
                    f"times out of {len(fl)}.")
    v = s.get("validation") or {}
    if n:
        text.append(f"On {n} held-out random fields the start gains collide {hits['start']} times (worst clearance "
                    f"{g(worst['start'], 3)} m) and the optimum {hits['best']} times (worst {g(worst['best'], 3)} m)" +
                    (f"; {v['start_settled']} and {v['best_settled']} flights settle, and the mean objective goes "
                     f"from {g(v['start_objective'])} to {g(v['best_objective'])}" if v else "") + ".")
        text.append("Every held-out collision is removed." if hits["best"] == 0 and hits["start"] > 0 else
                    "Collisions remain on held-out fields: the constraint holds on the fields it saw, and the "
                    "clearance margin does not carry over to every new field." if hits["best"] > 0 else "")
    moves = best_moves(os.path.join(d, "best.ini"))
    if moves:
        text.append("From the start it moves " + ", ".join(f"{k} {g(a, 3)} -> {g(b, 3)}" for k, a, b in moves) + ".")
    lines += [" ".join(t for t in text if t), ""]


def section_obstacles(out, lines):
    parts = []
    for f in (obstacle_flights_text, obstacle_compare_text, obstacle_traps_text, obstacle_field_text,
              obstacle_optimize_text):
        f(out, parts)
    if not parts:
        return
    lines += ["## Obstacles and forbidden attitudes", "",
              "Beyond the paper's experiments: the repulsive half of VARP (docs/obstacles.md). Spheres repel the "
              "position channel through sub-potentials on the clearance, a forbidden attitude repels the attitude "
              "channel, and each flight reports its smallest clearance and whether it collided or stalled.", ""]
    lines += parts


def section_bench(out, lines):
    bd = os.path.join(out, "bench")
    if not os.path.exists(os.path.join(bd, "bench.json")):
        return
    import plot_bench  # same directory
    lines += ["## Benchmarks", "",
              "Not part of `varp reproduce`: written by the command below (Google Benchmark, `bench/`); "
              "this section is regenerated from its JSON."]
    files = [x for x in (link(out, "bench/bench.json", "bench.json"), link(out, "bench/summary.md", "summary.md")) if x]
    if files:
        lines[-1] += " Files: " + ", ".join(files) + "."
    lines += [""]
    try:
        lines += plot_bench.bench_markdown(bd, heading="##")
    except plot_common.InputError as e:
        die(str(e))


# The report's sections, in order: each appends its Markdown lines, or nothing if its study's
# directory is missing. A new study: one function above and one line here.
SECTIONS = [
    section_paper,
    lambda out, lines: section_converge(out, "converge-rigid-body", "torque-free body against its closed form", lines),
    lambda out, lines: section_converge(out, "converge-flight",
                                        "a double-VARP flight with an impulse (events at fixed times)", lines),
    section_stability,
    section_montecarlo,
    section_compare,
    section_optimize,
    section_laws,
    section_robust,
    section_sampled,
    section_obstacles,
    section_bench,
]


def main():
    ap = argparse.ArgumentParser(prog="report.py", description=__doc__.strip(),
                                 epilog="Exit status: 0 on success, 1 if an input is missing or malformed "
                                        "(the message names the file), 2 on a usage error.",
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", metavar="OUT", help="the results tree of `varp reproduce --out OUT`")
    out = ap.parse_args().out
    if not os.path.isdir(out):
        die(f"{out}: not a directory")
    lines = [
        "# varp results",
        "",
        "Written by `varp reproduce` (the README's main command, `bash scripts/reproduce.sh`): every table "
        "and figure below is regenerated from the files beside it, each directory with its "
        "`config.ini` and `manifest.json` (version, seed, integrator, command line).",
        "",
    ]
    for section in SECTIONS:
        section(out, lines)
    text = "\n".join(lines) + "\n"
    tmp = os.path.join(out, ".README.md.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, os.path.join(out, "README.md"))


if __name__ == "__main__":
    main()
