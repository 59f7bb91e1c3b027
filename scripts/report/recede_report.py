#!/usr/bin/python3
"""recede report: PNG + SVG plots and an index.html from recede outputs, drawn with matplotlib
(Debian's python3-matplotlib). Called by `recede report INPUT... --out DIR`; can be run directly:

    /usr/bin/python3 recede_report.py --out DIR [--clearance INDEX=CSV] INPUT...

INPUT kinds (detected from the files present):
  run       a `recede run --out` folder: trajectory.csv, metrics.json, config.resolved.yaml
            -> joint q/qd/qdd/jerk vs time with limits (paper Figs. 5-7), error to the goal vs
               time (Fig. 3), clearance along the path (CSV computed by `recede report`)
  p2p       a `recede experiment p2p` folder: trials.csv, summary.json
            -> final error per trial and T_F vs its lower bound (Fig. 4)
  sweep     a sweep folder (results.db) or a .db file -> planning-time box plots per pipeline and
            family, success rates
  bench     a `recede bench` folder (runs.csv, summary.json) -> the same from the CSV
  modes     a folder whose sub-folders are run folders (e.g. the Simbody control modes)
            -> execution time, final error, final speed per run and joint 1 over time (Fig. 8)
Exit codes: 0 done, 2 bad input, 1 plotting failed."""
import argparse
import csv
import html
import json
import math
import os
import re
import sqlite3
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    sys.stderr.write("recede report: matplotlib is missing (apt-get install python3-matplotlib): "
                     "%s\n" % e)
    sys.exit(1)

DPI = 100
SIZE = (10.0, 6.0)  # inches -> 1000 x 600 px PNG, 720 x 432 pt SVG
KINDS = ("q", "qd", "qdd", "jerk")
UNITS = {"q": "rad", "qd": "rad/s", "qdd": "rad/s$^2$", "jerk": "rad/s$^3$"}
LIMIT_KEYS = {"qd": "velocity", "qdd": "acceleration", "jerk": "jerk"}


class BadInput(Exception):
    pass


def save(fig, out, name, figures, caption):
    """Writes NAME.png and NAME.svg; records them for the HTML page."""
    fig.set_size_inches(*SIZE)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, name + "." + ext), dpi=DPI, format=ext)
    plt.close(fig)
    figures.append((name, caption))


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fnum(x):
    try:
        v = float(x)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


# ---------------------------------------------------------------- limits
def read_limits(path):
    """limits.yaml -> {joint: {lower, upper, velocity, acceleration, jerk}} (yaml if present)."""
    try:
        import yaml
        with open(path) as f:
            doc = yaml.safe_load(f)
        return {k: {kk: float(vv) for kk, vv in v.items()} for k, v in doc["joints"].items()}
    except ImportError:
        out = {}
        with open(path) as f:
            for line in f:
                m = re.match(r"\s*(\w+):\s*\{(.*)\}", line)
                if m and "lower" in m.group(2):
                    out[m.group(1)] = {k: float(v) for k, v in
                                       re.findall(r"(\w+):\s*([-0-9.eE+]+)", m.group(2))}
        return out


def run_config(d):
    """(limits dict or {}, goal list or None) from config.resolved.yaml."""
    path = os.path.join(d, "config.resolved.yaml")
    if not os.path.exists(path):
        return {}, None
    try:
        import yaml
        with open(path) as f:
            cfg = yaml.safe_load(f)
    except Exception:
        return {}, None
    limits = {}
    lim = (cfg.get("robot") or {}).get("limits")
    if lim:
        lim = lim if os.path.isabs(lim) else os.path.join(d, lim)
        if os.path.exists(lim):
            limits = read_limits(lim)
    goal = (cfg.get("task") or {}).get("goal")
    return limits, goal if isinstance(goal, list) else None


# ---------------------------------------------------------------- run
def report_run(d, label, out, figures, tables, clearance_csv):
    rows = read_csv(os.path.join(d, "trajectory.csv"))
    if not rows:
        raise BadInput("%s/trajectory.csv has no samples" % d)
    cols = list(rows[0].keys())
    joints = [c[2:] for c in cols if c.startswith("q_")]
    t = [float(r["t"]) for r in rows]
    limits, goal = run_config(d)
    fig, axes = plt.subplots(2, 2, sharex=True)
    for ax, kind in zip(axes.flat, KINDS):
        for i, j in enumerate(joints):
            line, = ax.plot(t, [float(r["%s_%s" % (kind, j)]) for r in rows], lw=1.0,
                            label="joint %d" % (i + 1))
            lj = limits.get(j)
            if lj:
                lo, hi = ((lj.get("lower"), lj.get("upper")) if kind == "q" else
                          (-lj.get(LIMIT_KEYS[kind], float("nan")), lj.get(LIMIT_KEYS[kind])))
                if lo is not None and hi is not None:
                    for v in (lo, hi):
                        ax.axhline(v, color=line.get_color(), ls="--", lw=0.6, alpha=0.6)
        if kind != "q" and limits:
            # Velocity/acceleration/jerk limits dwarf the signals: zoom to the signal, limits
            # that fall outside are listed in the title.
            vals = [abs(float(r["%s_%s" % (kind, j)])) for r in rows for j in joints]
            m = max(vals) if vals else 1.0
            ax.set_ylim(-1.15 * m - 1e-9, 1.15 * m + 1e-9)
        ax.set_ylabel("%s [%s]" % (kind, UNITS[kind]))
        ax.set_title({"q": "position", "qd": "velocity", "qdd": "acceleration",
                      "jerk": "jerk"}[kind] + (" (dashed: limits)" if kind == "q" and limits else
                                               " (limits off scale: see utilisation)" if limits
                                               else ""))
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0][0].legend(fontsize=7, ncol=2)
    fig.suptitle("%s: joint trajectories" % label)
    save(fig, out, label + "_joints", figures,
         "%s: joint positions, velocities, accelerations and jerks vs time with their limits "
         "(paper Figs. 5-7)" % label)

    # Per-kind utilisation: |x| / limit, so every limit is visible on one scale.
    if limits:
        fig, ax = plt.subplots()
        for kind in ("qd", "qdd", "jerk"):
            util = []
            for r in rows:
                util.append(max(abs(float(r["%s_%s" % (kind, j)])) / limits[j][LIMIT_KEYS[kind]]
                                for j in joints if j in limits))
            ax.plot(t, util, label="%s / limit (max over joints)" % kind)
        ax.axhline(1.0, color="k", ls="--", lw=0.8, label="limit")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("fraction of the limit")
        ax.legend()
        ax.grid(alpha=0.3)
        ax.set_title("%s: limit utilisation" % label)
        save(fig, out, label + "_limit_use", figures,
             "%s: velocity, acceleration and jerk as a fraction of their limits" % label)

    g = goal or [float(rows[-1]["q_" + j]) for j in joints]
    err = [max(abs(float(r["q_" + j]) - g[i]) for i, j in enumerate(joints)) for r in rows]
    fig, ax = plt.subplots()
    ax.semilogy(t, [max(e, 1e-16) for e in err])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("max |q - q_goal| [rad]")
    ax.set_title("%s: error to the goal (%s)" % (label, "task goal" if goal else "final sample"))
    ax.grid(alpha=0.3, which="both")
    save(fig, out, label + "_error", figures,
         "%s: MPC convergence, joint-space error to the goal vs time (paper Fig. 3)" % label)

    if clearance_csv:
        cr = read_csv(clearance_csv)
        ct = [float(r["t_s"]) for r in cr]
        cd = [fnum(r["clearance_m"]) for r in cr]
        fig, ax = plt.subplots()
        ax.plot(ct, [c * 1000 if c is not None else float("nan") for c in cd], label="distance")
        ax.axhline(0.0, color="r", lw=0.8)
        odd = [(x, c) for x, c, r in zip(ct, cd, cr) if c is not None and c <= 0 and
               r.get("in_collision") == "0"]
        hit = [(x, c) for x, c, r in zip(ct, cd, cr) if r.get("in_collision") == "1"]
        if odd:
            ax.plot([x for x, _ in odd], [c * 1000 for _, c in odd], "o", mfc="none", color="orange",
                    label="distance <= 0 but in_collision false (%d samples; FCL/libccd)" % len(odd))
        if hit:
            ax.plot([x for x, _ in hit], [c * 1000 for _, c in hit], "rx", label="in collision")
        if odd or hit:
            ax.legend(fontsize=8)
        free = [c for c, r in zip(cd, cr) if c is not None and (c > 0 or r.get("in_collision") != "1")]
        tables.append(("%s: clearance (fresh fcl every 10 ms)" % label, ["quantity", "value"], [
            ["samples", len(cr)], ["min distance [m]", min(cd_ for cd_ in cd if cd_ is not None)],
            ["min distance > 0 [m]", min((c for c in free if c > 0), default=None)],
            ["samples in collision", len(hit)], ["distance <= 0 but free", len(odd)]]))
        ax.set_xlabel("time [s]")
        ax.set_ylabel("clearance [mm]")
        ax.set_title("%s: distance to the nearest obstacle along the path (fresh fcl)" % label)
        ax.grid(alpha=0.3)
        save(fig, out, label + "_clearance", figures,
             "%s: clearance along the executed path" % label)

    metrics = {}
    mp = os.path.join(d, "metrics.json")
    if os.path.exists(mp):
        with open(mp) as f:
            metrics = json.load(f)
    keep = ["success", "collision_free", "planning_time_s", "controller_time_s",
            "execution_time_s", "final_error_rad", "max_limit_violation", "min_clearance_m"]
    tables.append(("%s: metrics.json" % label, ["metric", "value"],
                   [[k, metrics.get(k)] for k in keep if k in metrics] +
                   [["samples", len(rows)], ["duration [s]", t[-1] - t[0]]]))


# ---------------------------------------------------------------- p2p
def report_p2p(d, label, out, figures, tables):
    rows = read_csv(os.path.join(d, "trials.csv"))
    if not rows:
        raise BadInput("%s/trials.csv has no trials" % d)
    trial = [int(r["trial"]) for r in rows]
    fig, ax = plt.subplots()
    for key, name in (("error_q_rad", "|q - q_goal| [rad]"), ("error_qd_rad_s", "|qd| [rad/s]"),
                      ("error_qdd_rad_s2", "|qdd| [rad/s$^2$]")):
        ax.semilogy(trial, [max(fnum(r[key]) or 1e-17, 1e-17) for r in rows], ".", label=name)
    ax.axhline(1e-3, color="k", ls="--", lw=0.8, label="tolerance 1e-3")
    ax.set_xlabel("trial")
    ax.set_ylabel("final error (inf-norm)")
    conv = sum(int(r["converged"]) for r in rows)
    ax.set_title("%s: final errors, %d/%d converged" % (label, conv, len(rows)))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    save(fig, out, label + "_final_error", figures,
         "%s: final position/velocity/acceleration error of every trial (paper Fig. 4)" % label)
    if "initial_error_rad" in rows[0]:  # paper Figs. 3-4: initial vs final error of every pair
        fig, ax = plt.subplots()
        ax.semilogy([fnum(r["initial_error_rad"]) for r in rows],
                    [max(fnum(r["error_q_rad"]) or 1e-17, 1e-17) for r in rows], "o", ms=3)
        ax.axhline(1e-3, color="k", ls="--", lw=0.8, label="tolerance 1e-3")
        ax.set_xlabel("initial error |q_goal - q_start| (inf-norm) [rad]")
        ax.set_ylabel("final error |q - q_goal| (inf-norm) [rad]")
        ax.set_title("%s: initial vs final error, %d/%d converged" % (label, conv, len(rows)))
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
        save(fig, out, label + "_initial_vs_final", figures,
             "%s: initial vs final position error of every pair (paper Figs. 3-4)" % label)
    fig, ax = plt.subplots()
    lb = [fnum(r["lower_bound_s"]) for r in rows]
    tf = [fnum(r["final_time_s"]) for r in rows]
    ax.plot(lb, tf, "o", ms=3)
    m = max(v for v in tf if v is not None)
    ax.plot([0, m], [0, m], "k--", lw=0.8, label="T_F = lower bound")
    ax.set_xlabel("per-joint time-optimal lower bound [s]")
    ax.set_ylabel("final time T_F [s]")
    ax.set_title("%s: final time vs its lower bound" % label)
    ax.legend()
    ax.grid(alpha=0.3)
    save(fig, out, label + "_final_time", figures,
         "%s: the MPC's final time against the time-optimal lower bound" % label)
    summ = {}
    sp = os.path.join(d, "summary.json")
    if os.path.exists(sp):
        with open(sp) as f:
            summ = json.load(f)
    tables.append(("%s: p2p summary" % label, ["quantity", "value"], [
        ["pairs", len(rows)], ["converged", conv],
        ["worst final error [rad]", max(fnum(r["error_q_rad"]) or 0 for r in rows)],
        ["max limit violation", summ.get("max_limit_violation")],
        ["median re-solve [s]", (summ.get("solve_step_time_s") or {}).get("median")],
        ["T_F min/median/max [s]", "%s / %s / %s" % tuple(
            (summ.get("final_time_s") or {}).get(k) for k in ("min", "median", "max"))]]))


# ---------------------------------------------------------------- bench / sweep
def sweep_rows(path):
    try:
        c = sqlite3.connect("file:%s?mode=ro" % path, uri=True)
        fmt = c.execute("SELECT value FROM meta WHERE key='format'").fetchone()
    except sqlite3.DatabaseError as e:
        raise BadInput("%s: not a recede bench database (%s)" % (path, e))
    if not fmt or fmt[0] != "recede-bench":
        raise BadInput("%s: not a recede bench database" % path)
    rows = c.execute("SELECT pipeline, family, solved, planning_time_s FROM runs").fetchall()
    c.close()
    return [{"pipeline": r[0], "family": r[1], "solved": bool(r[2]), "time": r[3]} for r in rows]


def bench_rows(d):
    planner = "planner"
    sp = os.path.join(d, "summary.json")
    if os.path.exists(sp):
        with open(sp) as f:
            planner = json.load(f).get("planner", planner)
    return [{"pipeline": planner, "family": r["family"], "solved": r["solved"] == "1",
             "time": float(r["planning_time_s"])} for r in read_csv(os.path.join(d, "runs.csv"))]


def report_bench(rows, label, out, figures, tables):
    if not rows:
        raise BadInput("%s: no runs" % label)
    pipelines = sorted({r["pipeline"] for r in rows})
    families = sorted({r["family"] for r in rows})
    fig, ax = plt.subplots()
    data, names, pos = [], [], []
    k = 0
    for fam in families:
        for p in pipelines:
            v = [r["time"] for r in rows if r["family"] == fam and r["pipeline"] == p and r["solved"]]
            k += 1
            data.append(v if v else [float("nan")])
            names.append("%s\n%s" % (fam, p))
            pos.append(k)
        k += 0.5
    ax.boxplot(data, positions=pos, widths=0.6)
    ax.set_xticks(pos)
    ax.set_xticklabels(names, rotation=60, ha="right", fontsize=7)
    ax.set_yscale("log")
    ax.set_ylabel("planning time of solved runs [s]")
    ax.set_title("%s: planning time per family and pipeline" % label)
    ax.grid(alpha=0.3, axis="y", which="both")
    save(fig, out, label + "_planning_time", figures,
         "%s: planning-time distributions (validator-accepted runs) per family and pipeline"
         % label)
    fig, ax = plt.subplots()
    width = 0.8 / len(pipelines)
    table = []
    for i, p in enumerate(pipelines):
        rates = []
        for fam in families:
            rs = [r for r in rows if r["family"] == fam and r["pipeline"] == p]
            s = sum(r["solved"] for r in rs)
            rates.append(100.0 * s / len(rs) if rs else float("nan"))
            ts = sorted(r["time"] for r in rs if r["solved"])
            med = ts[len(ts) // 2] if len(ts) % 2 else (
                0.5 * (ts[len(ts) // 2 - 1] + ts[len(ts) // 2]) if ts else None)
            table.append([p, fam, len(rs), s, "%.1f %%" % (100.0 * s / len(rs)) if rs else "",
                          "%.4g" % med if med is not None else ""])
        ax.bar([j + i * width for j in range(len(families))], rates, width, label=p)
    ax.set_xticks([j + 0.4 - width / 2 for j in range(len(families))])
    ax.set_xticklabels(families, rotation=30, ha="right", fontsize=8)
    ax.set_ylim(0, 105)
    ax.set_ylabel("success rate [%]")
    ax.set_title("%s: success rate (planner solved and validator accepted)" % label)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    save(fig, out, label + "_success", figures, "%s: success rate per family and pipeline" % label)
    tables.append(("%s: runs per pipeline and family" % label,
                   ["pipeline", "family", "runs", "solved", "success", "median time [s]"], table))


# ---------------------------------------------------------------- control modes / run groups
def report_modes(d, subdirs, label, out, figures, tables):
    names, exec_t, final_e, final_v, rows_t = [], [], [], [], []
    fig2, ax2 = plt.subplots()
    for s in subdirs:
        with open(os.path.join(d, s, "metrics.json")) as f:
            m = json.load(f)
        names.append(s)
        exec_t.append(fnum(m.get("execution_time_s")) or float("nan"))
        final_e.append(fnum(m.get("final_error_rad")) or float("nan"))
        fs = m.get("final_speed_rad_s")
        final_v.append(fnum(fs) if fs is not None else float("nan"))
        events = m.get("simulator_events")
        rows_t.append([s, m.get("success"), exec_t[-1], final_e[-1], final_v[-1],
                       len(events) if isinstance(events, list) else events])
        tp = os.path.join(d, s, "trajectory.csv")
        if os.path.exists(tp):
            tr = read_csv(tp)
            j1 = [c for c in tr[0] if c.startswith("q_")][0] if tr else None
            if j1:
                ax2.plot([float(r["t"]) for r in tr], [float(r[j1]) for r in tr], label=s)
    fig, axes = plt.subplots(1, 3)
    for ax, vals, title in zip(axes, (exec_t, final_e, final_v),
                               ("execution time [s]", "final error [rad]", "final speed [rad/s]")):
        ax.bar(range(len(names)), vals)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=30, ha="right", fontsize=7)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle("%s: comparison" % label)
    save(fig, out, label + "_modes", figures,
         "%s: execution time, final error and final speed per run (control modes: paper Fig. 8)"
         % label)
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("joint 1 position [rad]")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    ax2.set_title("%s: joint 1 per run" % label)
    save(fig2, out, label + "_modes_joint1", figures, "%s: joint 1 position per run" % label)
    tables.append(("%s: per run" % label, ["run", "success", "execution time [s]",
                                           "final error [rad]", "final speed [rad/s]",
                                           "simulator events"], rows_t))


# ---------------------------------------------------------------- main
def label_of(path, used):
    name = os.path.basename(os.path.normpath(path)) or "input"
    if name.endswith(".db"):
        name = name[:-3]
    base = re.sub(r"[^A-Za-z0-9_.-]", "_", name)
    label, k = base, 2
    while label in used:
        label, k = "%s_%d" % (base, k), k + 1
    used.add(label)
    return label


def fmt(v):
    if isinstance(v, float):
        return "%.6g" % v
    return html.escape(str(v))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--clearance", action="append", default=[], help="INDEX=CSV")
    ap.add_argument("inputs", nargs="+")
    a = ap.parse_args()
    clearance = {}
    for c in a.clearance:
        i, _, f = c.partition("=")
        clearance[int(i)] = f
    os.makedirs(a.out, exist_ok=True)
    figures, tables, used, sources = [], [], set(), []
    try:
        for idx, inp in enumerate(a.inputs):
            if not os.path.exists(inp):
                raise BadInput("input '%s' does not exist" % inp)
            label = label_of(inp, used)
            has = (lambda f: os.path.exists(os.path.join(inp, f))) if os.path.isdir(inp) else (
                lambda f: False)
            if os.path.isfile(inp) and inp.endswith(".db"):
                kind = "sweep"
                report_bench(sweep_rows(inp), label, a.out, figures, tables)
            elif has("results.db"):
                kind = "sweep"
                report_bench(sweep_rows(os.path.join(inp, "results.db")), label, a.out, figures,
                             tables)
            elif has("trajectory.csv"):
                kind = "run"
                report_run(inp, label, a.out, figures, tables, clearance.get(idx))
            elif has("trials.csv"):
                kind = "p2p"
                report_p2p(inp, label, a.out, figures, tables)
            elif has("runs.csv"):
                kind = "bench"
                report_bench(bench_rows(inp), label, a.out, figures, tables)
            else:
                subs = sorted(s for s in os.listdir(inp) if os.path.isdir(os.path.join(inp, s)) and
                              os.path.exists(os.path.join(inp, s, "metrics.json"))) if \
                    os.path.isdir(inp) else []
                if not subs:
                    raise BadInput("'%s' is not a run, p2p, bench or sweep folder (no "
                                   "trajectory.csv, trials.csv, runs.csv, results.db or run "
                                   "sub-folders)" % inp)
                kind = "modes"
                report_modes(inp, subs, label, a.out, figures, tables)
            sources.append((label, kind, os.path.abspath(inp)))
    except BadInput as e:
        sys.stderr.write("recede: error: report: %s\n" % e)
        return 2
    with open(os.path.join(a.out, "index.html"), "w") as f:
        f.write("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>recede report</title>"
                "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
                "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;"
                "padding:2px 8px;text-align:right}th{background:#eee}img{max-width:100%}"
                "</style></head><body>\n<h1>recede report</h1>\n<h2>Inputs</h2><ul>\n")
        for label, kind, path in sources:
            f.write("<li><b>%s</b> (%s): <code>%s</code></li>\n" % (
                html.escape(label), kind, html.escape(path)))
        f.write("</ul>\n<h2>Summary tables</h2>\n")
        for title, header, rows in tables:
            f.write("<h3>%s</h3><table><tr>%s</tr>\n" % (
                html.escape(title), "".join("<th>%s</th>" % html.escape(h) for h in header)))
            for r in rows:
                f.write("<tr>%s</tr>\n" % "".join("<td>%s</td>" % fmt(v) for v in r))
            f.write("</table>\n")
        f.write("<h2>Figures</h2>\n")
        for name, caption in figures:
            f.write("<figure><img src='%s.png' alt='%s'><figcaption>%s "
                    "(<a href='%s.svg'>SVG</a>)</figcaption></figure>\n" % (
                        name, html.escape(name), html.escape(caption), name))
        f.write("</body></html>\n")
    for name, _ in figures:
        print("%s.png %s.svg" % (name, name))
    print("report: %d figures (PNG + SVG) and index.html in %s" % (len(figures), a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
