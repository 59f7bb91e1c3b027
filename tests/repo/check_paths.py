#!/usr/bin/python3
"""Fails when a tracked file names a path outside the repository: a sibling folder of the
checkout, or an absolute path of one particular machine (see PATTERNS).
Usage: check_paths.py SOURCE_DIR. Reads the files git tracks (every file below SOURCE_DIR when it
is not a git checkout, e.g. an unpacked source archive); binary files are passed over."""
import os
import re
import subprocess
import sys

SOURCE = os.path.abspath(sys.argv[1])
SELF = os.path.relpath(os.path.abspath(__file__), SOURCE)
# Built from pieces so that this file does not match itself.
SIBLING = r"\.\./" + "shared" + r"\b"
MACHINE_ROOTS = "|".join(["work", "home/[A-Za-z_][\\w.-]*", "root", "Users", "mnt", "media", "srv"])
PATTERNS = [
    (re.compile(SIBLING), "a folder beside the checkout"),
    (re.compile(r"(?<![\w.~$}])/(?:" + MACHINE_ROOTS + r")/[\w.-]"), "an absolute path of a machine"),
    (re.compile(r"\b[A-Z]:\\\\[\w]"), "a Windows absolute path"),
]


def tracked_files():
    try:
        out = subprocess.run(["git", "-C", SOURCE, "ls-files", "-z"], capture_output=True,
                             check=True).stdout
        return [f for f in out.decode().split("\0") if f]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for root, dirs, names in os.walk(SOURCE):
            dirs[:] = [d for d in dirs if d != ".git" and not d.startswith("build") and d != "out"]
            files += [os.path.relpath(os.path.join(root, n), SOURCE) for n in names]
        return files


def main():
    files = tracked_files()
    if len(files) < 50:
        print("FAIL: only %d files found under %s" % (len(files), SOURCE))
        return 1
    hits = []
    for rel in files:
        if rel == SELF:
            continue
        path = os.path.join(SOURCE, rel)
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError:
            continue
        if b"\0" in data:
            continue
        text = data.decode("utf-8", errors="replace")
        for n, line in enumerate(text.splitlines(), 1):
            for pattern, what in PATTERNS:
                m = pattern.search(line)
                if m:
                    hits.append("%s:%d: %s: '%s'" % (rel, n, what, m.group(0)))
    for h in hits:
        print(h)
    print("%d tracked files read, %d paths outside the repository" % (len(files), len(hits)))
    return 1 if hits else 0


sys.exit(main())
