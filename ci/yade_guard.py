#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Run YADE safely: a wall-clock limit, a cap on stderr lines, and a summary of its warnings.

YADE 2023.02a can recurse forever in the lubrication law and print "minimal sub-step reached"
tens of GB in minutes; it ignores SIGPIPE, so `| head` does not stop it. This guard reads its
stderr line by line, kills the whole process group past --max-lines or --timeout, and writes a
summary (distinct warning messages with counts, exit status) to --log.

usage: yade_guard.py [--timeout S] [--max-lines N] [--log FILE] [--stdout FILE] [--stderr FILE]
                     -- yade -n -x script.py ARGS...
--stdout/--stderr keep a copy of YADE's streams (stderr up to the line cap).
Exit status: YADE's, or 124 on timeout, 125 when the line cap was hit.
"""
import argparse
import collections
import os
import re
import signal
import subprocess
import sys
import threading
import time


def normalise(line):
    """A warning reduced to `<LEVEL> Class: message` with numbers blanked, so repeats count together."""
    line = re.sub(r"\x1b\[[0-9;]*m", "", line).strip()
    m = re.match(r"^(<\w+>)\s+(\w+):\d+\s+.*?\)(?: const)?: (.*)$", line)
    if m:
        line = f"{m.group(1)} {m.group(2)}: {m.group(3)}"
    line = re.sub(r"[-+]?\d+(\.\d+)?([eE][-+]?\d+)?", "#", line)
    return line[:160]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--max-lines", type=int, default=20000)
    ap.add_argument("--log", default=None)
    ap.add_argument("--stdout", default=None, help="copy YADE's stdout into this file")
    ap.add_argument("--stderr", default=None, help="copy YADE's stderr (up to --max-lines lines) into this file")
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.cmd[1:] if a.cmd and a.cmd[0] == "--" else a.cmd
    if not cmd:
        ap.error("no command")
    start = time.time()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True, text=True, errors="replace")
    counts = collections.Counter()
    verdict = {"why": None}
    stdout_lines = []

    def kill(why):
        verdict["why"] = why
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    def read_stdout():
        for line in proc.stdout:
            stdout_lines.append(line)

    t = threading.Thread(target=read_stdout, daemon=True)
    t.start()
    timer = threading.Timer(a.timeout, kill, args=("timeout",))
    timer.start()
    n = 0
    err_copy = open(a.stderr, "w") if a.stderr else None
    for line in proc.stderr:
        n += 1
        if err_copy is not None and n <= a.max_lines:
            err_copy.write(line)
        if re.search(r"WARN|ERROR|FATAL|Traceback|Error", line):
            counts[normalise(line)] += 1
        if n > a.max_lines and verdict["why"] is None:
            kill("too many stderr lines")
    proc.wait()
    timer.cancel()
    t.join(timeout=5)
    if err_copy is not None:
        err_copy.close()
    if a.stdout:
        with open(a.stdout, "w") as f:
            f.write("".join(stdout_lines))
    rc = proc.returncode
    if verdict["why"] == "timeout":
        rc = 124
    elif verdict["why"] is not None:
        rc = 125
    summary = [
        f"command: {' '.join(cmd)}",
        f"exit: {rc}" + (f" (killed: {verdict['why']})" if verdict["why"] else ""),
        f"wall seconds: {time.time() - start:.1f}",
        f"stderr lines: {n}",
    ]
    for msg, c in counts.most_common(20):
        summary.append(f"{c:8d} x {msg}")
    text = "\n".join(summary) + "\n"
    if a.log:
        with open(a.log, "w") as f:
            f.write(text)
    if rc != 0:
        sys.stderr.write(text)
        sys.stderr.write("".join(stdout_lines[-20:]))
    sys.exit(rc)


if __name__ == "__main__":
    main()
