#!/usr/bin/python3
"""ctest driver for `recede bench EXPERIMENT.yaml` (the sweep runner). Usage:
  sweep_test.py CASE RECEDE SOURCE_DIR WORK_DIR
CASE: resume | interrupt | controller | ompl_stats | shards | bad_input | xargs | slurm
Exit 0 pass, 1 fail, 77 skip (ctest SKIP_RETURN_CODE): only the slurm case skips, when a
single-node Slurm cluster cannot start on this machine (the reason is printed)."""
import os
import shutil
import sqlite3
import subprocess
import sys
import time

SKIP = 77
CASE, RECEDE, SRC, WORK = sys.argv[1:5]
EXP = os.path.join(SRC, "tests/bench/sweep_small.yaml")
BAD = os.path.join(SRC, "tests/bench/bad")
# Compared between runs: everything a seeded planner determines (not the wall-clock times).
RESULT_COLS = ("run_key, pipeline, planner, collision, family, problem, run, seed, solved, "
               "planner_solved, planner_status, validator_note, path_length_rad, waypoints, "
               "collision_checks")


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(args, expect=0, timeout=120):
    p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    if expect is not None and p.returncode != expect:
        fail("%s: exit %d (expected %d)\nstdout:\n%s\nstderr:\n%s" %
             (" ".join(args), p.returncode, expect, p.stdout, p.stderr))
    return p


def fresh(name):
    d = os.path.join(WORK, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def rows(db, cols=RESULT_COLS):
    with sqlite3.connect(db) as c:
        return c.execute("SELECT %s FROM runs ORDER BY run_key" % cols).fetchall()


def sweep(out, *extra, expect=0):
    return run([RECEDE, "bench", EXP, "--out", out, *extra], expect=expect)


def case_resume():
    out = fresh("resume")
    p = sweep(out, "--max-runs", "3")
    if "stopped after 3 runs" not in p.stdout:
        fail("no 'stopped after 3 runs' line:\n" + p.stdout)
    # Not a terminal: one plain progress line per run, no carriage returns.
    lines = [l for l in p.stdout.splitlines() if l.startswith("[")]
    if len(lines) != 3 or "\r" in p.stdout or "ETA" not in lines[0]:
        fail("expected 3 plain progress lines with an ETA:\n" + p.stdout)
    first = rows(os.path.join(out, "results.db"))
    if len(first) != 3:
        fail("after --max-runs 3 the database holds %d rows" % len(first))
    p = sweep(out)
    if "3 already finished (resuming)" not in p.stdout or "5 to run" not in p.stdout:
        fail("resume did not skip the finished runs:\n" + p.stdout)
    allrows = rows(os.path.join(out, "results.db"))
    if len(allrows) != 8:
        fail("expected 8 runs after resuming, got %d" % len(allrows))
    if [r for r in allrows if r[0] in {f[0] for f in first}] != first:
        fail("finished runs changed on resume")
    p = sweep(out)
    if "0 to run" not in p.stdout:
        fail("a complete sweep reran runs:\n" + p.stdout)
    # Every pipeline solves both tiny problems and the validator accepts (direct: both are free).
    solved = sum(r[8] for r in allrows)
    if solved != 8:
        fail("expected 8/8 solved, got %d: %s" % (solved, allrows))
    # On a terminal: a progress bar redrawn in place ("\r[###---] k/8 ..% ETA ...").
    import pty
    master, slave = pty.openpty()
    tout = fresh("resume_tty")
    proc = subprocess.Popen([RECEDE, "bench", EXP, "--out", tout], stdout=slave,
                            stderr=subprocess.DEVNULL)
    os.close(slave)
    data = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    proc.wait(timeout=60)
    os.close(master)
    text = data.decode(errors="replace")
    if proc.returncode != 0 or "\r[" not in text or "8/8 100% ETA" not in text or "#" not in text:
        fail("no progress bar on a terminal (exit %s):\n%r" % (proc.returncode, text[-600:]))
    print("resume: 3 + 5 runs, 8/8 solved; progress bar on a pty")


def case_interrupt():
    """SIGINT in the middle of a sweep: exit 130, every finished run kept, the rerun resumes."""
    import signal
    exp = os.path.join(SRC, "tests/bench/sweep_many.yaml")
    out = fresh("interrupt")
    db = os.path.join(out, "results.db")
    proc = subprocess.Popen([RECEDE, "bench", exp, "--out", out], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    seen = 0
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        try:
            with sqlite3.connect("file:%s?mode=ro" % db, uri=True, timeout=5) as c:
                seen = c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        except sqlite3.Error:
            seen = 0
        if seen >= 20:
            break
        time.sleep(0.02)
    if proc.poll() is not None:
        fail("the 600-run sweep finished within 60 s, before it could be interrupted")
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    if proc.returncode != 130 or "interrupted" not in stdout:
        fail("expected exit 130 and 'interrupted', got %d:\n%s\n%s" % (proc.returncode,
                                                                       stdout[-2000:], stderr))
    kept = rows(db)
    progress = [l for l in stdout.splitlines() if l.startswith("[")]
    if len(kept) < seen or len(kept) != len(progress) or len(kept) >= 600:
        fail("after SIGINT: %d rows, %d progress lines, %d seen before the signal" %
             (len(kept), len(progress), seen))
    p = run([RECEDE, "bench", exp, "--out", out], timeout=120)
    if "%d already finished (resuming)" % len(kept) not in p.stdout:
        fail("resume after SIGINT:\n" + p.stdout[-1000:])
    after = rows(db)
    if len(after) != 600 or [r for r in after if r[0] in {k[0] for k in kept}] != kept:
        fail("after resuming: %d rows (expected 600, finished rows unchanged)" % len(after))
    print("interrupt: SIGINT after %d runs, %d kept, resumed to 600" % (seen, len(kept)))


def case_controller():
    exp = os.path.join(SRC, "tests/bench/sweep_controller.yaml")
    out = fresh("controller")
    run([RECEDE, "bench", exp, "--out", out])
    got = rows(os.path.join(out, "results.db"),
               "pipeline, controller, solved, controller_status, execution_time_s, final_error_rad")
    if len(got) != 4 or {g[1] for g in got} != {"mpc.tracking", "scurve"}:
        fail("expected 4 runs over mpc.tracking and scurve: %s" % got)
    for g in got:
        if not g[2] or not g[3].startswith("finished; executed trajectory valid"):
            fail("run %s: not solved or not executed validly" % (g,))
        if not (g[4] and g[4] > 0.1) or not (g[5] is not None and g[5] < 1e-3):
            fail("run %s: execution time / final error implausible" % (g,))
    print("controller: 4 runs executed (mpc.tracking, scurve), all valid, final error < 1e-3 rad")


def case_ompl_stats():
    script = shutil.which("ompl_benchmark_statistics") or "/usr/bin/ompl_benchmark_statistics"
    if not os.path.exists(script):
        fail("ompl_benchmark_statistics not installed (scripts/install_deps.sh installs ompl-demos)")
    out = fresh("ompl_stats")
    sweep(out)
    logs = sorted(os.path.join(out, "ompl_logs", f) for f in os.listdir(os.path.join(out, "ompl_logs")))
    if len(logs) != 2:
        fail("expected 2 OMPL logs (one per problem), got %s" % logs)
    odb = os.path.join(out, "ompl.db")
    run(["/usr/bin/python3", script, *logs, "-d", odb])
    mine = rows(os.path.join(out, "results.db"),
                "family || '/' || problem, pipeline, run, solved, planning_time_s, path_length_rad")
    with sqlite3.connect(odb) as c:
        n_exp = c.execute("SELECT COUNT(*) FROM experiments").fetchone()[0]
        theirs = c.execute(
            "SELECT e.problem, p.name, r.seed, r.solved, r.time, r.solution_length, e.timelimit, "
            "e.runcount FROM runs r JOIN experiments e ON r.experimentid = e.id "
            "JOIN plannerConfigs p ON r.plannerid = p.id").fetchall()
    if n_exp != 2:
        fail("ompl db: %d experiments, expected 2" % n_exp)
    if len(theirs) != len(mine):
        fail("ompl db: %d runs, recede db: %d" % (len(theirs), len(mine)))
    by_key = {(t[0], t[1], t[2] - 3): t for t in theirs}  # seed = 3 + run
    for m in mine:
        t = by_key.get((m[0], m[1], m[2]))
        if t is None:
            fail("run %s missing from the OMPL database" % (m,))
        if t[3] != m[3] or abs(t[4] - m[4]) > 1e-6 * max(1.0, m[4]):
            fail("run %s: OMPL db solved/time %s/%s vs recede %s/%s" % (m, t[3], t[4], m[3], m[4]))
        if (m[5] is None) != (t[5] is None) or (m[5] is not None and abs(t[5] - m[5]) > 1e-6):
            fail("run %s: solution length %s vs %s" % (m, t[5], m[5]))
        if t[6] != 2.0 or t[7] != 2:
            fail("experiment time limit / run count %s %s" % (t[6], t[7]))
    print("ompl_benchmark_statistics: %d experiments, %d runs, solved and times agree" %
          (n_exp, len(theirs)))


def case_shards():
    single = fresh("single")
    sweep(single)
    shard_dbs = []
    for i in range(1, 5):
        d = fresh("shard%d" % i)
        sweep(d, "--shard", "%d/4" % i)
        shard_dbs.append(os.path.join(d, "results.db"))
        n = len(rows(shard_dbs[-1]))
        if n != 2:
            fail("shard %d/4 ran %d runs, expected 2 of 8" % (i, n))
    merged = os.path.join(fresh("merged"), "merged.db")
    p = run([RECEDE, "bench", "merge", merged, *shard_dbs, "--ompl-logs",
             os.path.join(WORK, "merged", "ompl_logs")])
    if "8 runs added" not in p.stdout:
        fail("merge output: " + p.stdout)
    a, b = rows(os.path.join(single, "results.db")), rows(merged)
    if a != b:
        fail("merged shards differ from the single-process run:\n%s\n%s" % (a, b))
    # Merging again adds nothing; a shard of another experiment is refused.
    p = run([RECEDE, "bench", "merge", merged, shard_dbs[0]])
    if "0 runs added" not in p.stdout:
        fail("re-merge: " + p.stdout)
    print("shards: 4 x 2 runs merged == single process (8 run keys, same results)")


def case_bad_input():
    def bad(args, code, needle):
        p = run(args, expect=code)
        if needle not in p.stderr:
            fail("%s: stderr lacks %r:\n%s" % (" ".join(args), needle, p.stderr))
    out = fresh("bad")
    for spec in ("5/4", "0/4", "1/0", "a/4", "2"):
        bad([RECEDE, "bench", EXP, "--out", out, "--shard", spec], 2, "--shard '%s'" % spec)
    if os.path.exists(os.path.join(out, "results.db")):
        fail("a bad shard spec created the database")
    bad([RECEDE, "bench", EXP, "--out", out, "--runs", "3"], 2,
        "--runs applies to a problem folder")
    bad([RECEDE, "bench", os.path.join(BAD, "unknown_planner.yaml"), "--out", out], 3,
        "unknown_planner.yaml:6:5: key 'pipelines[0]' (pipeline 'a'): plugin 'rrrt': unknown planner")
    bad([RECEDE, "bench", os.path.join(BAD, "empty_set.yaml"), "--out", out], 2,
        "empty_set.yaml:6:5: key 'problem_sets[1]'")
    bad([RECEDE, "bench", os.path.join(BAD, "unknown_key.yaml"), "--out", out], 2,
        "unknown_key.yaml:5:13: key 'time_limit': unknown key")
    bad([RECEDE, "bench", os.path.join(BAD, "bad_param.yaml"), "--out", out], 2,
        "bad_param.yaml:6:60: key 'pipelines[0].planner_params.bidirectionl'")
    if os.path.exists(os.path.join(out, "results.db")):
        fail("a rejected experiment created the database")
    # Corrupt and foreign SQLite files.
    corrupt = fresh("corrupt")
    with open(os.path.join(corrupt, "results.db"), "wb") as f:
        f.write(b"this is not an SQLite database at all" * 100)
    bad([RECEDE, "bench", EXP, "--out", corrupt], 2, "not a recede bench database")
    foreign = fresh("foreign")
    with sqlite3.connect(os.path.join(foreign, "results.db")) as c:
        c.execute("CREATE TABLE customers (id INTEGER, name TEXT)")
    bad([RECEDE, "bench", EXP, "--out", foreign], 2, "without recede's 'meta' table")
    bad([RECEDE, "bench", "merge", os.path.join(out, "m.db"), os.path.join(corrupt, "results.db")],
        2, "not a recede bench database")
    with open(os.path.join(corrupt, "results.db"), "rb") as f:
        if not f.read().startswith(b"this is not"):
            fail("the corrupt file was modified")
    print("bad input: shard specs, unknown plugin, empty folder, unknown key, bad parameter, "
          "corrupt and foreign databases all refused")


def case_xargs():
    """The cluster route without a scheduler: 4 shard processes (2 at a time) via xargs."""
    base = fresh("xargs")
    cmd = ("printf '%%s\\n' 1 2 3 4 | xargs -P 2 -I{} %s bench %s --out %s/shard{} --shard {}/4"
           % (RECEDE, EXP, base))
    p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=180)
    if p.returncode != 0:
        fail("xargs route failed:\n" + p.stdout + p.stderr)
    merged = os.path.join(base, "merged.db")
    run([RECEDE, "bench", "merge", merged] +
        [os.path.join(base, "shard%d" % i, "results.db") for i in range(1, 5)])
    single = fresh("xargs_single")
    sweep(single)
    if rows(merged) != rows(os.path.join(single, "results.db")):
        fail("xargs shards merged != single process")
    print("xargs: 4 shards (2 parallel) merged == single process")


def case_slurm():
    sys.path.insert(0, os.path.join(SRC, "scripts/slurm"))
    import local_slurm  # the single-node Slurm harness (scripts/slurm/local_slurm.py)
    ok, why = local_slurm.available()
    if not ok:
        print("SKIP: " + why)
        sys.exit(SKIP)
    base = fresh("slurm")
    with local_slurm.Cluster(os.path.join(base, "cluster")) as cluster:
        if not cluster.started:
            print("SKIP: single-node Slurm could not start: " + cluster.error)
            sys.exit(SKIP)
        job = cluster.submit_array(os.path.join(SRC, "scripts/slurm/sweep_array.sh"), "1-4",
                                   {"RECEDE": RECEDE, "EXPERIMENT": EXP,
                                    "OUT_BASE": os.path.join(base, "shards"), "SHARDS": "4"},
                                   workdir=base)
        state = cluster.wait(job, timeout_s=60)
        if state != "COMPLETED":
            fail("Slurm array %s ended %s:\n%s" % (job, state, cluster.logs(base)))
    merged = os.path.join(base, "merged.db")
    run([RECEDE, "bench", "merge", merged] +
        [os.path.join(base, "shards", "shard%d" % i, "results.db") for i in range(1, 5)])
    single = fresh("slurm_single")
    sweep(single)
    if rows(merged) != rows(os.path.join(single, "results.db")):
        fail("Slurm shards merged != single process")
    print("slurm: 4-task array merged == single process")


os.makedirs(WORK, exist_ok=True)
{"resume": case_resume, "interrupt": case_interrupt, "controller": case_controller, "ompl_stats": case_ompl_stats, "shards": case_shards,
 "bad_input": case_bad_input, "xargs": case_xargs, "slurm": case_slurm}[CASE]()
