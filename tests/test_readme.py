"""Every code block of README.md runs as written, from a directory outside the repository.

The rule (also stated in the README):

- the ```python blocks of one ``##`` section (with its ``###`` subsections) form one script: they run in order, in
  one fresh Python process, so a block may use names defined by an earlier block of the same section, never those
  of another section;
- in ```bash blocks, every command that starts with ``jaxrail`` runs in a shell (each ``&&``-joined part on its
  own), the commands of one section in order in one directory, so a command may read a file an earlier one
  wrote; installation lines (``python3 -m venv``, ``pip install``, activating the environment) and
  ``python -m pytest`` are not run.

Each section runs in its own empty temporary directory, so a snippet that reads a file by a path relative to the
repository root fails here. The shell commands are run by tests/test_readme_commands.py (a file of its own, so
that the two halves can run on different test workers).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


def _sections(text: str):
    """``[(heading, [(language, code), ...]), ...]`` for the ``##`` sections of the README, in order."""
    sections, heading, blocks, before = [], "(top)", [], ""
    lines = iter(text.splitlines())
    for line in lines:
        if line.startswith("## "):
            sections.append((heading, blocks))
            heading, blocks = line[3:].strip(), []
            continue
        m = re.match(r"^```(\w*)\s*$", line)
        if m:
            body = []
            for inner in lines:
                if inner.startswith("```"):
                    break
                body.append(inner)
            # a bare block right after a line "prints" is the output of the section's code so far
            lang = m.group(1) or ("prints" if before.strip().rstrip(":") == "prints" else "")
            blocks.append((lang, "\n".join(body)))
        if line.strip():
            before = line
    sections.append((heading, blocks))
    return [(h, b) for h, b in sections if b]


def _jaxrail_commands(code: str):
    out = []
    for line in code.splitlines():
        for part in line.split("&&"):
            part = part.strip()
            if part.startswith("jaxrail ") or part == "jaxrail":
                out.append(part)
    return out


SECTIONS = _sections(README.read_text(encoding="utf-8"))
PYTHON = [(h, "\n\n".join(c for lang, c in b if lang == "python")) for h, b in SECTIONS]
PYTHON = [(h, c) for h, c in PYTHON if c.strip()]
PRINTS = {h: [c for lang, c in b if lang == "prints"] for h, b in SECTIONS}
BASH = [(h, [cmd for lang, c in b if lang in ("bash", "sh", "console") for cmd in _jaxrail_commands(c)])
        for h, b in SECTIONS]
BASH = [(h, cmds) for h, cmds in BASH if cmds]


def _env():
    return {**os.environ, "MPLBACKEND": "Agg"}


def test_the_readme_has_blocks_to_run():
    assert len(PYTHON) >= 4 and len(BASH) >= 1


@pytest.mark.parametrize("heading, code", PYTHON, ids=[h for h, _ in PYTHON])
def test_python_blocks_of_a_section_run(heading, code, tmp_path):
    script = tmp_path / "readme_section.py"
    script.write_text(code, encoding="utf-8")
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=_env(), capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, f"README section {heading!r} failed:\n{code}\n--- stderr ---\n{proc.stderr[-4000:]}"
    printed = [line.rstrip() for line in proc.stdout.splitlines()]
    for block in PRINTS.get(heading, []):  # every line the README says its code prints, to the digits shown
        for line in block.splitlines():
            if line.strip():
                assert line.rstrip() in printed, (f"README section {heading!r} says it prints\n{line}\nbut its "
                                                  f"code printed:\n{proc.stdout[-4000:]}")


def test_the_readme_prints_blocks_are_found():
    assert sum(len(v) for v in PRINTS.values()) >= 3
    assert PRINTS["Use from Python"] == [
        "HuntingMode(speed=83.31 m/s (299.9 km/h), frequency=1.221 Hz, wavelength=68.21 m, result: crossing)"]
