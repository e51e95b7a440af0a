"""Execute a notebook of notebooks/ top to bottom (used by the tests/test_*_notebook.py files).

The run fails on any cell error, on a cell that plots but stores no ``image/png`` output (the figures must show
in the executed notebook, with the inline backend), and on a notebook that chooses a non-interactive backend.

A test may run a notebook reduced: ``parameters={"n_map": 16}`` puts a cell with these assignments right after the
notebook's cell tagged ``parameters`` (papermill's convention), which must assign every name given. The committed
notebook is the full run.

Run as a script to execute notebooks and write them back with their outputs (what is committed):

    python tests/_notebook.py notebooks/01_hunting_stability.ipynb [...]
"""

import re
import sys
import time
from pathlib import Path

import nbclient
import nbformat

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"

# jr.plot helpers that return data, not a figure
_NOT_FIGURES = {"mode_branches"}
_PLOTS = re.compile(r"\bplt\.|\.plot\(|savefig|^\s*fig\b\s*(,[^=\n]*)?=(?!=)", re.MULTILINE)
_JR_PLOT = re.compile(r"\bjr\.plot\.(\w+)\(")


def plots(source: str) -> bool:
    """Whether a code cell draws a figure: calls a figure function of ``jr.plot``, pyplot (``plt.``), a
    ``.plot(`` method or ``savefig``, or assigns a ``fig``."""
    if any(name not in _NOT_FIGURES for name in _JR_PLOT.findall(source)):
        return True
    return bool(_PLOTS.search(source))


def inject(nb, parameters: dict) -> None:
    """Insert a cell assigning ``parameters`` after the cell tagged ``parameters``, which must assign each name."""
    tagged = [i for i, c in enumerate(nb.cells) if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, f"the notebook needs exactly one cell tagged 'parameters', it has {len(tagged)}"
    source = nb.cells[tagged[0]].source
    missing = [k for k in parameters if not re.search(rf"^{re.escape(k)}\s*=", source, re.MULTILINE)]
    assert not missing, f"the parameters cell assigns no {missing}: {source!r}"
    cell = nbformat.v4.new_code_cell("\n".join(f"{k} = {v!r}" for k, v in parameters.items()))
    cell.metadata["tags"] = ["injected-parameters"]
    nb.cells.insert(tagged[0] + 1, cell)


def execute(path: Path, timeout: int = 300, record_timing: bool = True, parameters: dict | None = None):
    """Execute the notebook at ``path`` with a kernel on this interpreter; return the executed notebook.
    ``parameters``: values that replace those of the notebook's ``parameters`` cell (:func:`inject`)."""
    nb = nbformat.read(path, as_version=4)
    if parameters:
        inject(nb, parameters)
    client = nbclient.NotebookClient(nb, timeout=timeout, kernel_name="python3", record_timing=record_timing,
                                     resources={"metadata": {"path": str(path.parent)}})
    # run the kernel with this interpreter (the project's venv), whatever "python3" points to elsewhere
    km = client.create_kernel_manager()
    km.kernel_cmd = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    client.km = km
    client.execute()
    return nb


def check(nb) -> None:
    """Fail on a cell error, a non-interactive backend, or a plotting cell that stored no image."""
    code = [c for c in nb.cells if c.cell_type == "code"]
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, "\n".join(f"{o['ename']}: {o['evalue']}" for o in errors)
    backend = [c.source for c in code if "matplotlib.use(" in c.source]
    assert not backend, f"a notebook keeps the inline backend (no matplotlib.use): {backend[0][:200]!r}"
    missing = [c.source.strip().splitlines()[0] for c in code if plots(c.source)
               and not any("image/png" in o.get("data", {}) for o in c.get("outputs", []))]
    assert not missing, ("plotting cells that stored no image/png (end each with the figure, e.g. `fig`, or "
                         f"plt.show()): {missing}")


def run_notebook(name: str, timeout: int = 300, parameters: dict | None = None):
    """Run ``notebooks/<name>`` (with ``parameters``, :func:`inject`), :func:`check` it and return it."""
    nb = execute(NOTEBOOKS / name, timeout=timeout, parameters=parameters)
    check(nb)
    return nb


def _cell_seconds(cell) -> float:
    from datetime import datetime

    t = cell.get("metadata", {}).get("execution", {})
    if "iopub.execute_input" not in t or "shell.execute_reply" not in t:
        return 0.0
    parse = lambda s: datetime.fromisoformat(s.replace("Z", "+00:00"))  # noqa: E731
    return (parse(t["shell.execute_reply"]) - parse(t["iopub.execute_input"])).total_seconds()


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        path = Path(arg).resolve()
        t0 = time.perf_counter()
        nb = execute(path, timeout=600)
        elapsed = time.perf_counter() - t0
        check(nb)
        slow = []
        for i, cell in enumerate(nb.cells):
            if cell.cell_type == "code":
                slow.append((_cell_seconds(cell), i))
                cell.metadata.pop("execution", None)  # timestamps would change the file on every run
        nbformat.write(nb, path)
        cells = ", ".join(f"cell {i}: {t:.1f} s" for t, i in sorted(slow, reverse=True)[:4])
        print(f"{path.name}: executed in {elapsed:.1f} s ({cells}), written back")
