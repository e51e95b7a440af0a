"""Entry point of the ``jaxrail`` command: it reads the command line before JAX is imported.

Importing a module of the package the usual way runs ``jaxrail/__init__.py`` first, which imports JAX and the whole
library (a few seconds). The command-line package ``jaxrail/cli/`` imports only the standard library at module
level, so this script reads it by itself, from its folder, as the package ``jaxrail.cli``: ``jaxrail --help``,
``jaxrail --version`` and wrong arguments then answer at once, and a command imports the rest of jaxrail (JAX
included) when it runs, through its own imports. This is the one place that reads a part of the package on its
own; ``python -m jaxrail`` and ``from jaxrail.cli import main`` import the package as usual.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys

__all__ = ["main"]


def _cli_package():
    """The package ``jaxrail.cli``, read without running ``jaxrail/__init__.py`` unless jaxrail is imported already."""
    if "jaxrail.cli" in sys.modules or "jaxrail" in sys.modules:
        return importlib.import_module("jaxrail.cli")
    package = importlib.util.find_spec("jaxrail")  # locates the package without running its __init__
    if package is None or not package.submodule_search_locations:
        raise SystemExit("jaxrail: the jaxrail package is not installed in this Python environment.")
    folder = os.path.join(list(package.submodule_search_locations)[0], "cli")
    spec = importlib.util.spec_from_file_location("jaxrail.cli", os.path.join(folder, "__init__.py"),
                                                  submodule_search_locations=[folder])
    module = importlib.util.module_from_spec(spec)
    sys.modules["jaxrail.cli"] = module
    try:
        spec.loader.exec_module(module)  # its own modules (jaxrail.cli.*) are found in its folder
    except BaseException:
        for name in [n for n in sys.modules if n == "jaxrail.cli" or n.startswith("jaxrail.cli.")]:
            del sys.modules[name]
        raise
    return module


def main(argv=None) -> int:
    """Run ``jaxrail`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    return _cli_package().main(argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
