"""examples/tour.ipynb executed end to end (nbclient, the venv's own kernel) in a temporary
directory: every cell runs without error, its figures are written, and the numbers it records
are the run's own summary.json. The checkout is not written to (the notebook is read, its
outputs stay in memory)."""

import json
import tempfile
from pathlib import Path

import nbclient
import nbformat

import granclust

NOTEBOOK = Path(__file__).resolve().parents[2] / "examples" / "tour.ipynb"


def test_the_tour_notebook_runs_and_records_the_runs_numbers():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    # Stored without outputs: what a reader opens is the code, not a stale result.
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")
    with tempfile.TemporaryDirectory(prefix="granclust-it-py-") as d:
        work = Path(d)
        client = nbclient.NotebookClient(nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": d}})
        client.execute()  # raises CellExecutionError naming the cell on any error
        errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
        assert errors == []
        for png in ("tour_profile.png", "tour_com_pdf.png", "tour_hexatic.png"):
            assert (work / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
        record = json.loads((work / "tour.json").read_text())
        an = granclust.RunDir(work / "tour-run").summary["analysis"]
        assert record["n_max_over_nc"] == an["n_max_over_nc"]
        assert record["sigma_over_R"] == an["com"]["sigma_over_R"]
        assert record["core_abs_psi6"] == an["hexatic"]["core_abs_psi6"]["value"]
        # The dense core of the default scene is a crystal (|ψ₆| → 1 there).
        assert record["core_abs_psi6"] > 0.95
        cc = json.loads((work / "tour-xc" / "crosscheck.json").read_text())
        assert record["crosscheck_outcome"] == (cc["outcome"] if cc["lammps"] else None)
