"""Execute notebooks/04_suspension_design.ipynb (the bogie coach's stability map, tuning and root finding): it must run
top to bottom without errors and store every figure. The test runs its map reduced to 16 x 16 designs (the
committed notebook is the 64 x 64 map; the sweep's chunking and plotting are the same at both sizes)."""

from _notebook import run_notebook


def test_suspension_design_notebook_executes():
    nb = run_notebook("04_suspension_design.ipynb", timeout=300, parameters={"n_map": 16})
    printed = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "256 points, 0 failed" in printed
