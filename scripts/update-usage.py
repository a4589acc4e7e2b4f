#!/usr/bin/env python3
"""Refreshes the --help blocks of converters/USAGE.md from the built CLI.

usage: scripts/update-usage.py BUILD_DIR
The first code block of the file is `volio --help`; the first code block under
each "## volio CMD" heading is `volio CMD --help`. Everything else is kept.
"""
import re, subprocess, sys

cli = sys.argv[1] + "/converters/volio"
path = "converters/USAGE.md"
lines = open(path).read().split("\n")
out, i, cmd, first = [], 0, None, True
while i < len(lines):
    line = lines[i]
    m = re.match(r"^## volio (\w+)", line)
    if m:
        cmd = m.group(1)
    if line == "```" and (first or cmd):
        args = [cli, "--help"] if first else [cli, cmd, "--help"]
        text = subprocess.run(args, capture_output=True, text=True, check=True).stdout.rstrip("\n")
        j = lines.index("```", i + 1)
        out += ["```"] + text.split("\n") + ["```"]
        i, first, cmd = j + 1, False, None
        continue
    out.append(line)
    i += 1
open(path, "w").write("\n".join(out))
