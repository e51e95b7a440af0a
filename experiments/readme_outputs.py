"""Run every Python section of README.md and keep what it prints, to compare the README's figures across changes.

The ``python`` blocks of one ``##`` section form one script (the rule of the README's tests); each section runs in
a fresh process in an empty temporary directory, as an interactive session (the value of every top-level expression
is printed), and its standard output is stored under the section's heading::

    python experiments/readme_outputs.py --out out/readme_before.json
    python experiments/readme_outputs.py --out out/readme_after.json --compare out/readme_before.json

``--compare`` prints the sections whose output changed, line by line, and exits with 1 if any did.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]


def sections(text: str):
    """``{heading: python source}`` of the README's ``##`` sections that hold ``python`` blocks."""
    out, heading, lines = {}, "(top)", iter(text.splitlines())
    for line in lines:
        if line.startswith("## "):
            heading = line[3:].strip()
            continue
        if re.match(r"^```python\s*$", line):
            body = []
            for inner in lines:
                if inner.startswith("```"):
                    break
                body.append(inner)
            out[heading] = out.get(heading, "") + "\n".join(body) + "\n"
    return out


# runs a section as an interactive session would: the value of every top-level expression is printed
_SESSION = """
import ast, sys
source = sys.stdin.read()
scope = {"__name__": "__main__"}
for node in ast.parse(source).body:
    if isinstance(node, ast.Expr):
        value = eval(compile(ast.Expression(node.value), "<readme>", "eval"), scope)
        if value is not None:
            print(repr(value))
    else:
        exec(compile(ast.Module([node], []), "<readme>", "exec"), scope)
"""


def run(source: str) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        p = subprocess.run([sys.executable, "-c", _SESSION], input=source, cwd=tmp, capture_output=True, text=True,
                           timeout=1800)
    return p.stdout if p.returncode == 0 else p.stdout + f"\n[exit {p.returncode}]\n" + p.stderr[-2000:]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/readme_outputs.json")
    ap.add_argument("--compare", default=None)
    ap.add_argument("--readme", default=str(ROOT / "README.md"))
    a = ap.parse_args(argv)
    outputs = {}
    for heading, source in sections(pathlib.Path(a.readme).read_text()).items():
        outputs[heading] = run(source)
        print(f"{heading}: {len(outputs[heading].splitlines())} lines", flush=True)
    pathlib.Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    pathlib.Path(a.out).write_text(json.dumps(outputs, indent=1))
    if not a.compare:
        return 0
    old = json.loads(pathlib.Path(a.compare).read_text())
    changed = 0
    for heading in sorted(set(old) | set(outputs)):
        before, after = old.get(heading), outputs.get(heading)
        if before != after:
            changed += 1
            print(f"--- {heading}")
            for x, y in zip((before or "").splitlines(), (after or "").splitlines()):
                if x != y:
                    print(f"  before: {x}\n  after:  {y}")
    print(f"{changed} of {len(outputs)} sections print something else")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
