#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""The other end of run.py's StderrCounter: count YADE's warning lines, forward every line.

Started by run.py (and rheology.py, through run.py's StderrCounter) with a plain Python, not
YADE: its stdin is the pipe YADE's fd 2 now writes into, its stderr the stream fd 2 was before,
its stdout a pipe back to the YADE process. Every line read is written unchanged to stderr, and
lines that look like warnings (WARN, ERROR, FATAL, Traceback, Error) are counted under the
guard's normalised message (ci/yade_guard.py's `normalise`). When a sentinel line arrives
(StderrCounter.drain; it carries the drain's number), the counts so far go back as one JSON line
on stdout with that number, so the YADE process
knows every line written before the sentinel has been counted and forwarded. EOF on stdin (YADE
exited) ends it.

It is a process of its own, not a thread in YADE, because YADE writes its log lines while the
Python thread that called it holds the interpreter lock: a pump thread waiting for that lock
cannot empty a full pipe, and both wait for ever (ci/stderr_pump_check.py reproduces this).
"""
import collections
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "ci"))
sys.dont_write_bytecode = True
from yade_guard import normalise  # noqa: E402

SENTINEL = b"\x00run.py-stderr-drained\x00"
PATTERN = ("WARN", "ERROR", "FATAL", "Traceback", "Error")


def main():
    counts = collections.Counter()
    lines = 0
    buf = b""
    while True:
        chunk = os.read(0, 65536)
        if not chunk:
            break
        buf += chunk
        *complete, buf = buf.split(b"\n")
        out = []
        for line in complete:
            if line.startswith(SENTINEL):
                if out:
                    os.write(2, b"".join(out))
                    out = []
                number = int(line[len(SENTINEL):] or 0)
                reply = {"drain": number, "stderr_lines": lines, "by_message": dict(counts.most_common())}
                sys.stdout.write(json.dumps(reply) + "\n")
                sys.stdout.flush()
                continue
            lines += 1
            text = line.decode("utf-8", "replace")
            if any(p in text for p in PATTERN):
                counts[normalise(text)] += 1
            out.append(line + b"\n")
        if out:
            os.write(2, b"".join(out))
    if buf:
        os.write(2, buf)


if __name__ == "__main__":
    main()
