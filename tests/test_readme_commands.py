"""Every ``jaxrail`` command in the ```bash blocks of README.md runs as written (the rule is in tests/test_readme.py):
the commands of one ``##`` section in order, in one empty temporary directory."""

import subprocess

import pytest
from test_readme import BASH, _env


@pytest.mark.parametrize("heading, commands", BASH, ids=[h for h, _ in BASH])
def test_jaxrail_commands_of_a_section_run(heading, commands, tmp_path):
    for command in commands:
        proc = subprocess.run(command, shell=True, cwd=tmp_path, env=_env(), capture_output=True, text=True,
                              timeout=900)
        assert proc.returncode == 0, f"README section {heading!r}: {command!r} failed:\n{proc.stderr[-4000:]}"
