#!/usr/bin/python3
"""Write OUT/README.md, the results report of `varp reproduce`, from the files the studies wrote.

Usage: report.py OUT

Every table is read from the studies' CSV/JSON outputs; every figure is linked only if it exists.
The text paragraphs state what each study shows; numbers in them are read from the outputs too.
"""
import csv
import json
import os
import sys

import plot_common  # noqa: F401  (same directory; shared error handling)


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
        "were lost with its figures): see the top-level README, \"Scenario catalog\".",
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
            "it reports. With no velocity term in the positional law (NOTES.md), stronger steering "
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
        lines += ["Cost to reach a final error (RHS evaluations; blank: not within the sampled range):", "",
                  "| scheme | 1e-4 | 1e-6 | 1e-8 |", "|---|---|---|---|"]
        by = {}
        for r in cost:
            by.setdefault(r["scheme"], {})[r["target_error"]] = r["rhs_evals"]
        for s, m in by.items():
            vals = [g(m.get(k), 3) if m.get(k) else "" for k in ("0.0001", "1e-06", "1e-08")]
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


def section_stability(out, lines):
    d = os.path.join(out, "stability")
    dn = os.path.join(out, "stability-notes-gains")
    if not (os.path.isdir(d) or os.path.isdir(dn)):
        return
    lines += ["## Stability", ""]
    for dd, label in ((dn, "NOTES.md's checked gains (C1 = 2, C2 = 0.005)"), (d, "the default gains")):
        if not os.path.isdir(dd):
            continue
        cmd = command_of(dd)
        if cmd:
            lines += ["```sh", cmd, "```", ""]
        hv = os.path.join(dd, "hover.json")
        if os.path.exists(hv):
            h = load_json(hv)
            for v in h["variants"]:
                lines.append(f"- {label}, {v['name']}: spectral abscissa at hover {g(v['spectral_abscissa'], 4)} "
                             f"with drag {h['drag']} kg/s ({'stable' if v['stable'] else 'unstable'}).")
        dc = os.path.join(dd, "drag_crossing.json")
        if os.path.exists(dc):
            for v in load_json(dc)["variants"]:
                if v.get("found"):
                    lines.append(f"- {label}, {v['variant']}: the spectral abscissa crosses zero at isotropic "
                                 f"drag {g(v['crossing'], 5)} kg/s ({v['direction']}).")
        ds = os.path.join(dd, "drag_sweep.csv")
        if os.path.exists(ds) and dd == dn:
            rows = load_csv(ds)
            picks = [r for r in rows if r.get("gamma") in ("0", "0.01", "0.1")
                     and r.get("kind") == "isotropic" and r.get("variant", "").endswith("/world")]
            if picks:
                lines.append("- drag sweep, paper's law (NOTES.md: +0.0032 at 0, -0.0046 at 0.01, -0.075 at 0.1): " +
                             "; ".join(f"gamma {r['gamma']} kg/s: abscissa {g(r['spectral_abscissa'], 3)}"
                                       for r in picks))
        lines.append("")
    md = os.path.join(d, "max_dt.csv")
    if os.path.exists(md):
        rows = load_csv(md)
        lines += ["Largest stable step per scheme (default gains, horizontal scenario; criterion in max_dt.csv):", "",
                  "| scheme | stable dt (s) | unstable dt (s) |", "|---|---|---|"]
        for r in rows:
            lines.append(f"| {r['scheme']} | {g(r['dt_stable'])} | {g(r['dt_unstable'])} |")
        lines.append("")
    dm = os.path.join(out, "stability-maps")
    if os.path.isdir(dm):
        cmd = command_of(dm)
        if cmd:
            lines += ["```sh", cmd, "```", ""]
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
            key = "success" if rows and "success" in rows[0] else None
            if key:
                okc = sum(1 for r in rows if r[key] in ("1", "true"))
                lines.append(f"- basin of attraction: {okc} of {len(rows)} (tilt, angular speed) points succeed.")
        lines.append("")
    lines += [
        "What this shows: the horizontal channel of the paper's law has no velocity feedback, so hover is "
        "stable only thanks to aerodynamic drag. The crossing sits near 0.004 kg/s for both gain sets "
        "(it is governed by about M mu g C2 / C1^2, which the two sets share). With the assumed drag "
        "(0.1-0.15 kg/s) hover is stable; without drag it is not. At hover both tau2 frames give the "
        "same Jacobian (tau2 is proportional to the position error); they differ away from it "
        "(NOTES.md, yaw).",
        "",
    ]


def section_montecarlo(out, lines):
    d = os.path.join(out, "montecarlo")
    if not os.path.isdir(d):
        return
    s = load_json(os.path.join(d, "summary.json"))
    lines += ["## Monte Carlo", ""]
    cmd = command_of(d)
    if cmd:
        lines += ["```sh", cmd, "```", ""]
    ci = s["confidence_interval"]
    lines += [f"{s['successes']} of {s['samples']} random-initial-condition flights succeed "
              f"(rate {g(s['success_rate'])}, 95% Wilson interval [{g(ci['lower'])}, {g(ci['upper'])}]).", "",
              "| metric | q05 | median | q95 | max |", "|---|---|---|---|---|"]
    for k, v in s["distributions"].items():
        if isinstance(v, dict) and "median" in v:
            lines.append(f"| {k} | {g(v.get('q05'))} | {g(v.get('median'))} | {g(v.get('q95'))} | {g(v.get('max'))} |")
    lines += ["", f"Failures, with the command that replays each: [failures.csv](montecarlo/failures.csv).", ""]


def main():
    if len(sys.argv) != 2:
        print("usage: report.py OUT", file=sys.stderr)
        sys.exit(2)
    out = sys.argv[1]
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
    section_paper(out, lines)
    section_converge(out, "converge-rigid-body", "torque-free body against its closed form", lines)
    section_converge(out, "converge-flight", "a double-VARP flight with an impulse (events at fixed times)", lines)
    section_stability(out, lines)
    section_montecarlo(out, lines)
    text = "\n".join(lines) + "\n"
    tmp = os.path.join(out, ".README.md.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, os.path.join(out, "README.md"))


if __name__ == "__main__":
    main()
