#!/usr/bin/env python3
"""The paper's control-mode experiment: runs configs/experiments/
control_modes_map{1..4}.yaml in each command mode with `recede run` and writes OUT/control_modes.csv
and OUT/control_modes.md.

  simulators/simbody/tools/control_modes_table.py --recede build/bin/recede --out out/cm
  ... --controller scurve     # RRT + S-curve (open-loop references, time_scale 0.7) instead

Columns: time_to_goal_s = first time after which every sample of trajectory.csv is within
goal_tolerance (1e-3 rad) of the goal with |qd| <= 1e-3 rad/s (empty: never); tracking error
(max / RMS over joints and steps, the Command's q_ref vs the simulated q at the step's end),
peak torque (max over joints, and as a fraction of that joint's effort limit) from the simbody
plugin's report_statistics entries; success, collision_free and within_limits from metrics.json
(the pipeline's independent validator)."""
import argparse
import csv
import json
import os
import subprocess
import sys

MODES = ["position", "position_velocity", "position_velocity_acceleration"]
ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../.."))


def time_to_goal(run_dir, goal, tol_q=1e-3, tol_qd=1e-3):
    with open(os.path.join(run_dir, "trajectory.csv")) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    qi = [i for i, h in enumerate(head) if h.startswith("q_")]
    qdi = [i for i, h in enumerate(head) if h.startswith("qd_")]
    t_in = None
    for r in rows[1:]:
        v = [float(x) for x in r]
        ok = all(abs(v[i] - g) <= tol_q for i, g in zip(qi, goal)) and all(
            abs(v[i]) <= tol_qd for i in qdi)
        if ok and t_in is None:
            t_in = v[0]
        elif not ok:
            t_in = None
    return t_in


def goal_of(run_dir):
    # config.resolved.yaml: task.goal as a flow list on one line
    with open(os.path.join(run_dir, "config.resolved.yaml")) as f:
        lines = f.read().splitlines()
    in_task = False
    for i, line in enumerate(lines):
        if line.startswith("task:"):
            in_task = True
        elif in_task and line.strip().startswith("goal:"):
            rest = line.split(":", 1)[1].strip()
            if rest.startswith("["):
                return [float(x) for x in rest.strip("[]").split(",")]
            vals = []
            for l in lines[i + 1:]:
                if not l.strip().startswith("-"):
                    break
                vals.append(float(l.strip()[1:]))
            return vals
        elif in_task and line and not line.startswith(" "):
            in_task = False
    raise RuntimeError("no task.goal in " + run_dir)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recede", default=os.path.join(ROOT, "build/bin/recede"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--controller", default="mpc.tracking", choices=["mpc.tracking", "scurve"])
    ap.add_argument("--maps", default="1,2,3,4")
    ap.add_argument("--time-scale", dest="time_scale", type=float, default=0.7,
                    help="scurve only: fraction of the limits it plans with")
    a = ap.parse_args()
    rows = []
    for mp in a.maps.split(","):
        cfg = os.path.join(ROOT, "configs/experiments/control_modes_map%s.yaml" % mp)
        for mode in MODES:
            run = os.path.join(a.out, "map" + mp, mode)
            cmd = [a.recede, "run", cfg, "--set", "simulator.params.command_mode=" + mode,
                   "--out", run]
            if a.controller == "scurve":
                cmd += ["--set", "controller.plugin=scurve", "--set", "planner.params.scorer=",
                        "--set", "controller.params.time_scale=%g" % a.time_scale]
            subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            with open(os.path.join(run, "metrics.json")) as f:
                m = json.load(f)
            ev = m.get("simulator_events", [])
            peak = [e for e in ev if e["kind"] == "peak_torque"]
            stat = {e["kind"]: e["value"] for e in ev if e["kind"].startswith("tracking_error")}
            pj = max(peak, key=lambda e: e["value"]) if peak else None
            pr = max(peak, key=lambda e: e["value"] / e["limit"]) if peak else None
            kinds = sorted({e["kind"] for e in ev if e["kind"] not in
                            ("peak_torque", "tracking_error_max", "tracking_error_rms")})
            ttg = time_to_goal(run, goal_of(run)) if os.path.exists(
                os.path.join(run, "trajectory.csv")) else None
            rows.append({
                "map": "map" + mp, "mode": mode, "controller": a.controller,
                "success": m["success"],
                "time_to_goal_s": "" if ttg is None else "%.3f" % ttg,
                "execution_time_s": "%.3f" % m["execution_time_s"],
                "tracking_error_max_rad": "%.2e" % stat["tracking_error_max"] if stat else "",
                "tracking_error_rms_rad": "%.2e" % stat["tracking_error_rms"] if stat else "",
                "peak_torque_nm": "%.1f (j%d)" % (pj["value"], pj["joint"] + 1) if pj else "",
                "peak_torque_rel": "%.2f (j%d)" % (pr["value"] / pr["limit"], pr["joint"] + 1)
                                   if pr else "",
                "collision_free": m["collision_free"],
                "within_limits": m.get("validation", {}).get("within_limits", ""),
                "events": " ".join(kinds),
                "message": m["message"],
            })
            print(rows[-1]["map"], mode, rows[-1]["success"], rows[-1]["message"], flush=True)
    keys = list(rows[0].keys())
    with open(os.path.join(a.out, "control_modes.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, "control_modes.md"), "w") as f:
        f.write("| " + " | ".join(keys) + " |\n|" + "---|" * len(keys) + "\n")
        for r in rows:
            f.write("| " + " | ".join(str(r[k]) for k in keys) + " |\n")
    print("wrote", os.path.join(a.out, "control_modes.csv"), "and control_modes.md")


if __name__ == "__main__":
    sys.exit(main())
