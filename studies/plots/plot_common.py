"""Shared helpers for the varp figure scripts (plot_flight.py, plot_converge.py,
plot_stability.py, plot_montecarlo.py, plot_sweep.py, plot_compare.py, plot_optimize.py).

The arguments every figure script takes (figure_parser: DIR [--png-out PNG_DIR], PNG_DIR
defaulting to DIR/figures), input loading (CSV, INI, JSON) with errors that name the offending
file, the common matplotlib style (Agg backend), a deterministic, atomic PNG writer, and the
report of what was written (one `wrote PATH` line per figure: `varp plot` reads them).
Needs only the Debian packages python3-numpy and python3-matplotlib.
"""

import argparse
import configparser
import csv
import json
import math
import os
import sys
import tempfile

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402  (backend must be chosen first)
    import numpy as np  # noqa: E402
except ImportError as _missing:
    # Without them no script can run, --help included: say which module and which interpreter.
    sys.stderr.write("%s: error: %s: the figures need matplotlib and numpy for %s (Debian: apt-get "
                     "install python3-matplotlib python3-numpy, as scripts/setup.sh does)\n"
                     % (os.path.basename(sys.argv[0]) or "plot_common.py", _missing, sys.executable))
    sys.exit(1)

HOVER_RPM = 3048.0  # paper, Section 3.4: RPM_ss = 3048 (from its reference [32])
HOVER_COLOR = "#f2b705"  # the paper's yellow, dark enough to see on white
IMPULSE_COLOR = "red"
SHIFT_COLOR = "magenta"
DPI = 100


class InputError(Exception):
    """An input file is missing or malformed; the message names the file."""


def run_main(prog, main):
    """Run main(); turn an InputError into a one-line message and exit status 1."""
    try:
        status = main()
    except InputError as e:
        sys.stderr.write("%s: error: %s\n" % (prog, e))
        sys.exit(1)
    sys.exit(status or 0)


EXIT_STATUS = ("Exit status: 0 on success, 1 if an input is missing or malformed (the message names "
               "the file), 2 on a usage error.")


def figure_parser(prog, doc, dir_help):
    """The command line every figure script takes: DIR [--png-out PNG_DIR] (--out is the same
    option), --help. doc is the script's docstring (shown by --help)."""
    ap = argparse.ArgumentParser(prog=prog, description=doc.strip(), epilog=EXIT_STATUS,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", metavar="DIR", help=dir_help)
    ap.add_argument("--png-out", "--out", dest="png_out", metavar="PNG_DIR",
                    help="directory for the PNGs (default: DIR/figures; created if missing)")
    return ap


def png_dir(args):
    """The PNG directory of parsed figure_parser arguments: --png-out, else DIR/figures."""
    return args.png_out if args.png_out else os.path.join(args.dir, "figures")


def require_dir(path):
    if not os.path.isdir(path):
        raise InputError("missing directory %s" % path)
    return path


def report_written(paths):
    """One `wrote PATH` line per figure written, on stdout (what `varp plot` lists)."""
    for p in paths:
        print("wrote %s" % p)


def warn(prog, msg):
    sys.stderr.write("%s: warning: %s\n" % (prog, msg))


def require_file(path):
    if not os.path.isfile(path):
        raise InputError("missing input file %s" % path)
    return path


def _to_float(text):
    # float() accepts "nan", "inf", "-inf" (any case) as well as the usual forms.
    return float(text)


def load_csv(path, numeric, text=(), min_rows=1):
    """Read a CSV file with a header row.

    numeric: columns that must parse as floats (empty cell -> nan);
    text: columns kept as strings. Other columns are ignored.
    Returns a dict column -> numpy float array (numeric) or list of str (text).
    """
    require_file(path)
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError("cannot read %s: %s" % (path, e))
    if not rows:
        raise InputError("%s is empty (no header row)" % path)
    header = [h.strip() for h in rows[0]]
    missing = [c for c in list(numeric) + list(text) if c not in header]
    if missing:
        raise InputError("%s lacks column(s) %s (header: %s)"
                         % (path, ", ".join(missing), ",".join(header)))
    body = [r for r in rows[1:] if r and any(c.strip() for c in r)]
    if len(body) < min_rows:
        raise InputError("%s has %d data row(s), needs at least %d" % (path, len(body), min_rows))
    idx = {c: header.index(c) for c in list(numeric) + list(text)}
    out = {c: np.empty(len(body)) for c in numeric}
    for c in text:
        out[c] = []
    for i, r in enumerate(body):
        line = i + 2
        if len(r) != len(header):
            raise InputError("%s line %d has %d fields, the header has %d"
                             % (path, line, len(r), len(header)))
        for c in numeric:
            cell = r[idx[c]].strip()
            if cell == "":
                out[c][i] = math.nan
                continue
            try:
                out[c][i] = _to_float(cell)
            except ValueError:
                raise InputError("%s line %d column %s: %r is not a number"
                                 % (path, line, c, cell))
        for c in text:
            out[c].append(r[idx[c]].strip())
    return out


def load_json(path, required=True):
    if not os.path.isfile(path):
        if required:
            raise InputError("missing input file %s" % path)
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise InputError("%s is not valid JSON: %s" % (path, e))


def load_ini(path):
    """Parse a varp config.ini; returns {section: {key: value}} with quotes stripped."""
    require_file(path)
    cp = configparser.ConfigParser(interpolation=None, comment_prefixes=("#", ";"),
                                   inline_comment_prefixes=None, strict=False)
    cp.optionxform = str  # keys are case-sensitive (Jx, Ceta, ...)
    try:
        with open(path) as f:
            cp.read_file(f)
    except (OSError, UnicodeDecodeError, configparser.Error) as e:
        raise InputError("%s is not a valid INI file: %s" % (path, e))
    out = {}
    for s in cp.sections():
        out[s] = {}
        for k, v in cp.items(s):
            v = v.strip()
            if len(v) >= 2 and v[0] == v[-1] and v[0] in "\"'":
                v = v[1:-1].strip()
            out[s][k] = v
    return out


def _trailing_parenthesis(text):
    """The last balanced '(...)' group at the end of text (without the parentheses), or ''."""
    text = text.rstrip()
    if not text.endswith(")"):
        return ""
    depth = 0
    for i in range(len(text) - 1, -1, -1):
        if text[i] == ")":
            depth += 1
        elif text[i] == "(":
            depth -= 1
            if depth == 0:
                return text[i + 1:-1].strip()
    return ""


def ini_param_docs(path):
    """{"section.key": (description, unit)} from the comment line above each key of a varp
    config.ini ("# attitude attraction C1, eq. (65) (1/s^2)" -> ("attitude attraction C1, eq. (65)",
    "1/s^2")). The unit is the trailing parenthesised group; "" when there is none."""
    require_file(path)
    docs, section, comment = {}, "", ""
    try:
        with open(path, encoding="utf-8") as f:
            for line in f:
                t = line.strip()
                if t.startswith("[") and t.endswith("]"):
                    section, comment = t[1:-1].strip(), ""
                elif t.startswith("#"):
                    comment = t[1:].strip()
                elif "=" in t and section:
                    key = t.split("=", 1)[0].strip()
                    unit = _trailing_parenthesis(comment)
                    desc = comment[:len(comment) - len(unit) - 2].rstrip() if unit else comment
                    docs[section + "." + key] = (desc, unit)
                    comment = ""
                else:
                    comment = ""
    except (OSError, UnicodeDecodeError) as e:
        raise InputError("cannot read %s: %s" % (path, e))
    return docs


def param_label(docs, name):
    """Axis label for a parameter "section.key": "section.key (unit)", then its description."""
    desc, unit = docs.get(name, ("", ""))
    label = "%s (%s)" % (name, unit) if unit else name
    return label + ("\n" + desc if desc else "")


def ini_float(ini, path, section, key, default=None):
    """A numeric entry of a parsed config.ini (default if absent, InputError if not a number)."""
    v = ini_get(ini, path, section, key, None if default is None else str(default))
    try:
        return float(v)
    except ValueError:
        raise InputError("%s: [%s] %s = %r is not a number" % (path, section, key, v))


def rad_s_to_rpm(w):
    return np.asarray(w, dtype=float) * 60.0 / (2.0 * math.pi)


def hover_rpm(ini, path):
    """The hover rotor speed sqrt(M g / (2 b)) of a config.ini's vehicle, in RPM (3048 for the
    paper's OS4 values); HOVER_RPM if the vehicle section is incomplete."""
    try:
        m = ini_float(ini, path, "vehicle", "mass", "nan")
        g = ini_float(ini, path, "vehicle", "g", "nan")
        b = ini_float(ini, path, "vehicle", "b", "nan")
        w = math.sqrt(m * g / (2 * b)) * 60 / (2 * math.pi)
    except (ValueError, ZeroDivisionError):
        w = float("nan")
    return w if math.isfinite(w) else HOVER_RPM


def truthy(values):
    """Booleans of CSV cells written as 1/0 or true/false."""
    return np.array([str(v).strip().lower() in ("1", "true", "yes") for v in values], dtype=bool)


def ini_get(ini, path, section, key, default=None):
    v = ini.get(section, {}).get(key)
    if v is None:
        if default is not None:
            return default
        raise InputError("%s lacks [%s] %s" % (path, section, key))
    return v


def parse_vec(text, n, what):
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise InputError("%s: %r is not a list of numbers" % (what, text))
    if len(v) != n:
        raise InputError("%s: %r has %d component(s), expected %d" % (what, text, len(v), n))
    return v


def parse_vec_list(text, what):
    """'x,y,z; x,y,z; ...' -> list of 3-vectors (empty string -> [])."""
    return [parse_vec(p.strip(), 3, what) for p in text.split(";") if p.strip()]


def parse_spheres(text, what):
    """obstacles.spheres 'x,y,z,r[,Cr,lr]; ...' -> list of (centre [x, y, z], radius) ('' -> [])."""
    out = []
    for p in text.split(";"):
        p = p.strip()
        if not p:
            continue
        try:
            v = [float(x) for x in p.split(",")]
        except ValueError:
            raise InputError("%s: sphere %r is not a list of numbers" % (what, p))
        if len(v) not in (4, 6):
            raise InputError("%s: sphere %r needs 4 or 6 numbers" % (what, p))
        out.append((v[:3], v[3]))
    return out


def parse_impulses(text, what):
    """'t:fx,fy,fz[:duration]; ...' -> list of (t, [fx, fy, fz], duration or None)."""
    out = []
    for p in text.split(";"):
        p = p.strip()
        if not p:
            continue
        parts = p.split(":")
        if len(parts) not in (2, 3):
            raise InputError("%s: impulse %r is not 't:fx,fy,fz[:duration]'" % (what, p))
        try:
            t = float(parts[0])
            dur = float(parts[2]) if len(parts) == 3 else None
        except ValueError:
            raise InputError("%s: impulse %r has a non-numeric time or duration" % (what, p))
        out.append((t, parse_vec(parts[1], 3, what), dur))
    return sorted(out, key=lambda x: x[0])


def apply_style():
    plt.rcParams.update({
        "figure.dpi": DPI,
        "savefig.dpi": DPI,
        "font.size": 11,
        "axes.titlesize": 12,
        "axes.labelsize": 11,
        "legend.fontsize": 9,
        "xtick.labelsize": 10,
        "ytick.labelsize": 10,
        "axes.grid": True,
        "grid.alpha": 0.35,
        "grid.linewidth": 0.6,
        "lines.linewidth": 1.4,
        "legend.framealpha": 0.85,
        "svg.hashsalt": "varp",  # (only for SVG; keeps any SVG output deterministic too)
    })


def save_png(fig, path):
    """Write fig to path atomically (temporary file in the same directory, then rename),
    without the Software/date metadata, so that reruns give identical bytes."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=d)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    finally:
        plt.close(fig)
    return path


def legend(ax, **kw):
    """ax.legend(**kw) if anything on ax has a label (a histogram of no settled flight has none;
    matplotlib would warn and draw an empty box)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def scheme_colors(names):
    """A stable colour per scheme name, in the order given."""
    cmap = plt.get_cmap("tab10")
    return {n: cmap(i % 10) for i, n in enumerate(names)}
