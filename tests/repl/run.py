#!/usr/bin/env python3
"""Runs one REPL transcript: `run.py CSGC TRANSCRIPT`.

A transcript is the session as a person would read it:
    > sphere(1);                    a line typed (everything after "> ")
    t=4 point=(0, 0, 1) ...         what the session answers (stdout and stderr
                                    together, in order)
    # a comment                     ignored
    #! args: FILE ...               extra arguments for `csgc repl` (paths are
                                    relative to the source tree)
    #! exit: 1                      the expected exit status (default 0)
The input is piped (not a terminal), so there are no prompts. On a mismatch
the runner prints a unified diff and exits 1.
"""
import difflib
import os
import subprocess
import sys
import tempfile


def main():
    csgc, transcript = sys.argv[1], sys.argv[2]
    source_dir = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(transcript))))
    args, expect_exit = [], 0
    typed, expected = [], []
    with open(transcript, encoding="utf-8") as f:
        for raw in f.read().splitlines():
            if raw.startswith("#! args:"):
                args += raw[len("#! args:"):].split()
            elif raw.startswith("#! exit:"):
                expect_exit = int(raw[len("#! exit:"):])
            elif raw.startswith("#"):
                continue
            elif raw.startswith("> ") or raw == ">":
                typed.append(raw[2:])
            else:
                expected.append(raw)
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, CSGC_HISTORY=os.path.join(tmp, "history"), TMPDIR=tmp)
        proc = subprocess.run([csgc, "repl"] + args, input="\n".join(typed) + "\n", cwd=source_dir,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                              timeout=120)
    actual = proc.stdout.splitlines()
    ok = actual == expected and proc.returncode == expect_exit
    if not ok:
        sys.stdout.write("".join(difflib.unified_diff([l + "\n" for l in expected], [l + "\n" for l in actual],
                                                      "expected", "actual")))
        if proc.returncode != expect_exit:
            print(f"exit status {proc.returncode}, expected {expect_exit}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
