"""Every file of the project that the README or ``docs/`` names in code quotes exists (paths from the project root,
or from ``jaxrail/`` as ``docs/theory.md`` writes the package's modules), so that no pointer outlives a move."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TEXTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("**/*.md"))]
_PATH = re.compile(r"`((?:[A-Za-z0-9_.-]+/)+[A-Za-z0-9_.-]+\.(?:py|md|ipynb|csv|json|png|toml|prr|whl))`")


def _named(text: Path) -> list[str]:
    return sorted(set(_PATH.findall(text.read_text(encoding="utf-8"))))


@pytest.mark.parametrize("text", TEXTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_named_files_exist(text):
    missing = [p for p in _named(text) if not ((ROOT / p).exists() or (ROOT / "jaxrail" / p).exists()
                                               or p.startswith(("out/", "/")))]
    assert not missing, f"{text.relative_to(ROOT)} names files that do not exist: {missing}"


def test_the_texts_name_files():
    assert len(_named(ROOT / "README.md")) > 20
