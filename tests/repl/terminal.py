#!/usr/bin/env python3
"""A real terminal session: `terminal.py CSGC`.

Runs `csgc repl` on a pseudo-terminal under script(1) and types at it: the
prompt must show, a statement over two lines must switch the prompt to
"...> ", a query must answer, the up arrow (ESC [ A) must recall the last
line from the history, and the history file must keep the lines afterwards.
"""
import os
import select
import subprocess
import sys
import tempfile
import time


def main():
    csgc = os.path.abspath(sys.argv[1])
    with tempfile.TemporaryDirectory() as tmp:
        history = os.path.join(tmp, "history")
        env = dict(os.environ, CSGC_HISTORY=history, TERM="xterm")
        proc = subprocess.Popen(["script", "-qfec", f"{csgc} repl --engine interp", "/dev/null"],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env)
        seen = b""

        def wait_for(text, timeout=30.0):
            nonlocal seen
            deadline = time.time() + timeout
            while text.encode() not in seen:
                left = deadline - time.time()
                if left <= 0:
                    raise SystemExit(f"timed out waiting for {text!r}; the terminal showed:\n{seen.decode(errors='replace')}")
                ready, _, _ = select.select([proc.stdout], [], [], left)
                if ready:
                    chunk = os.read(proc.stdout.fileno(), 65536)
                    if not chunk:
                        raise SystemExit(f"the session ended before {text!r}:\n{seen.decode(errors='replace')}")
                    seen += chunk

        def type_keys(keys):
            proc.stdin.write(keys.encode())
            proc.stdin.flush()

        try:
            wait_for("csg> ")
            type_keys("translate([0, 0, 1])\r")
            wait_for("...> ")
            type_keys("  sphere(1);\r")
            type_keys("ray 0 0 5 0 0 -1\r")
            wait_for("t=3 point=(0, 0, 2) normal=(0, 0, 1) entering leaf=0 sphere <repl>:2:3")
            mark = len(seen)
            type_keys("\x1b[A")  # recall the ray line, then change its origin
            wait_for("ray 0 0 5 0 0 -1")
            type_keys("\x08\x08\x08\x08\x08\x08\x08\x08\x08\x08\x08\x08\x08\x08\x08\x08" "ray 0 0 9 0 0 -1\r")
            wait_for("t=7 point=(0, 0, 2)")
            assert len(seen) > mark
            type_keys(":quit\r")
            proc.wait(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
        with open(history, encoding="utf-8", errors="replace") as f:
            saved = f.read()
        for line in ("translate([0, 0, 1])", "ray 0 0 9 0 0 -1"):
            if line not in saved and line.replace(" ", "\\040") not in saved:
                raise SystemExit(f"history file lacks {line!r}:\n{saved}")
    print("terminal session ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
