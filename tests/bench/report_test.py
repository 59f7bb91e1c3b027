#!/usr/bin/python3
"""ctest: `recede report` on a small run, a 3-pair p2p experiment, a sweep database and a
two-run comparison folder; every figure must be a valid PNG (magic, IHDR 1000 x 600) and SVG
(720 x 432 pt) and appear in index.html. Usage: report_test.py RECEDE SOURCE_DIR WORK_DIR"""
import os
import shutil
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

RECEDE, SRC, WORK = sys.argv[1:4]


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(args, expect=0):
    p = subprocess.run(args, capture_output=True, text=True, timeout=120)
    if p.returncode != expect:
        fail("%s: exit %d (expected %d)\n%s\n%s" % (" ".join(args), p.returncode, expect,
                                                    p.stdout, p.stderr))
    return p


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
rd = os.path.join(WORK, "run")
run([RECEDE, "run", os.path.join(SRC, "configs/direct_scurve.yaml"), "--out", rd, "--quiet"])
p2p = os.path.join(WORK, "p2p")
run([RECEDE, "experiment", "p2p", os.path.join(SRC, "configs/experiments/p2p_200.yaml"),
     "--pairs", "3", "--out", p2p])
sweep = os.path.join(WORK, "sweep")
run([RECEDE, "bench", os.path.join(SRC, "tests/bench/sweep_small.yaml"), "--out", sweep])
modes = os.path.join(WORK, "modes")
for m in ("mode_a", "mode_b"):
    shutil.copytree(rd, os.path.join(modes, m))
out = os.path.join(WORK, "report")
p = run([RECEDE, "report", rd, p2p, sweep, modes, "--out", out])
expected = ["run_joints", "run_limit_use", "run_error", "run_clearance", "p2p_final_error",
            "p2p_initial_vs_final",
            "p2p_final_time", "sweep_planning_time", "sweep_success", "modes_modes",
            "modes_modes_joint1"]
page = open(os.path.join(out, "index.html")).read()
for name in expected:
    png = os.path.join(out, name + ".png")
    svg = os.path.join(out, name + ".svg")
    for f in (png, svg):
        if not os.path.exists(f) or os.path.getsize(f) < 1000:
            fail("%s missing or tiny" % f)
    with open(png, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        fail("%s is not a PNG" % png)
    w, h = struct.unpack(">II", head[16:24])
    if (w, h) != (1000, 600):
        fail("%s is %dx%d, expected 1000x600" % (png, w, h))
    root = ET.parse(svg).getroot()
    if not root.tag.endswith("svg") or root.get("width") != "720pt" or root.get("height") != "432pt":
        fail("%s: root %s %sx%s, expected svg 720pt x 432pt" % (svg, root.tag, root.get("width"),
                                                                root.get("height")))
    if name + ".png" not in page:
        fail("index.html does not show %s" % name)
for needle in ("metrics.json", "p2p summary", "runs per pipeline and family", "clearance"):
    if needle not in page:
        fail("index.html lacks the table %r" % needle)
# Bad input: a folder with nothing to report -> exit 2 and a clear message.
empty = os.path.join(WORK, "nothing")
os.makedirs(empty)
p = run([RECEDE, "report", empty, "--out", os.path.join(WORK, "r2")], expect=2)
if "not a run, p2p, bench or sweep folder" not in p.stderr:
    fail("bad input message: " + p.stderr)
junk = os.path.join(WORK, "junk.db")
with open(junk, "wb") as f:
    f.write(b"not sqlite" * 100)
p = run([RECEDE, "report", junk, "--out", os.path.join(WORK, "r3")], expect=2)
if "not a recede bench database" not in p.stderr:
    fail("corrupt database message: " + p.stderr)
print("report: %d figures, PNG 1000x600 + SVG 720x432pt each, index.html with tables" %
      len(expected))
