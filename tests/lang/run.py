#!/usr/bin/python3
"""File-driven language tests: each .csg under tests/lang carries its
expectations as comments, and this runner checks stdout, stderr and the exit
status of csgc on it.

Directives (anywhere in the file, in // comments):
  // args: query --all           csgc subcommand and options (default: check,
                                 or query when the file has stdin lines)
  // stdin: 0 0 5 0 0 -1         a line fed to csgc's standard input
  // expect: 4                   the next stdout line; numbers compare to a
                                 relative 1e-12 (1e-6 with --precision f32)
  // expect-error 3:7: message   an error at line 3, column 7
  // expect-warning 3:7: message
  // expect-stderr: text         a substring of stderr
  // expect-exit: 1              the exit status (default: 1 if errors are
                                 expected, else 0)
Usage: run.py CSGC_BINARY FILE...
"""
import re
import subprocess
import sys


def numbers_match(want, got, rel):
    if want == got:
        return True
    try:
        w, g = float(want), float(got)
    except ValueError:
        return want == got
    if w == g:
        return True
    return abs(w - g) <= rel * max(1.0, abs(w))


def lines_match(want, got, rel):
    wt, gt = want.split(), got.split()
    return len(wt) == len(gt) and all(numbers_match(a, b, rel) for a, b in zip(wt, gt))


def run_one(csgc, path):
    text = open(path, encoding="utf-8", errors="replace").read()
    args, stdin, expect_out, expect_diag, expect_stderr, expect_exit = None, [], [], [], [], None
    for line in text.splitlines():
        m = re.search(r"//\s*(args|stdin|expect|expect-stderr|expect-exit):\s?(.*)$", line)
        d = re.search(r"//\s*expect-(error|warning)\s+(\d+:\d+):\s*(.*)$", line)
        if d:
            expect_diag.append((d.group(1), d.group(2), d.group(3).strip()))
        elif m:
            key, value = m.group(1), m.group(2).rstrip()
            if key == "args":
                args = value.split()
            elif key == "stdin":
                stdin.append(value)
            elif key == "expect":
                expect_out.append(value)
            elif key == "expect-stderr":
                expect_stderr.append(value)
            elif key == "expect-exit":
                expect_exit = int(value)
    if args is None:
        args = ["query"] if stdin else ["check"]
    cmd = [csgc, args[0], path] + args[1:]
    proc = subprocess.run(cmd, input="\n".join(stdin) + "\n", capture_output=True, text=True, errors="replace", timeout=60)
    problems = []
    rel = 1e-6 if "f32" in args else 1e-12
    got_out = proc.stdout.splitlines()
    if args[0] == "query" or expect_out:
        if len(got_out) != len(expect_out) or not all(
            lines_match(w, g, rel) for w, g in zip(expect_out, got_out)
        ):
            problems.append("stdout:\n  want: %r\n  got:  %r" % (expect_out, got_out))
    got_diag = re.findall(r"^.*?:(\d+:\d+): (error|warning): (.*)$", proc.stderr, re.M)
    got_diag = [(kind, pos, msg.strip()) for pos, kind, msg in got_diag]
    if sorted(got_diag) != sorted(expect_diag):
        problems.append("diagnostics:\n  want: %r\n  got:  %r" % (expect_diag, got_diag))
    for s in expect_stderr:
        if s not in proc.stderr:
            problems.append("stderr lacks %r" % s)
    if expect_exit is None:
        expect_exit = 1 if any(k == "error" for k, _, _ in expect_diag) else 0
    if proc.returncode != expect_exit:
        problems.append("exit status %d, want %d" % (proc.returncode, expect_exit))
    if problems:
        print("FAIL %s (%s)\n  %s\n  stderr:\n%s" % (path, " ".join(cmd), "\n  ".join(problems), proc.stderr))
        return False
    return True


def main():
    csgc, files = sys.argv[1], sys.argv[2:]
    failed = [f for f in files if not run_one(csgc, f)]
    print("%d passed, %d failed" % (len(files) - len(failed), len(failed)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
