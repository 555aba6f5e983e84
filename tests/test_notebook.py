"""The worked notebook runs as committed and shows the numbers the model gives."""

import json
from pathlib import Path

import pytest

NOTEBOOK = Path(__file__).resolve().parent.parent / "docs" / "examples" / "design-study.ipynb"


def _text(notebook) -> str:
    parts = []
    for cell in notebook["cells"]:
        for output in cell.get("outputs", []):
            parts.append(output.get("text", "") if isinstance(output.get("text", ""), str) else "".join(output["text"]))
            parts.append(str(output.get("data", {}).get("text/plain", "")))
    return "\n".join(parts)


def test_committed_notebook_carries_its_outputs():
    notebook = json.loads(NOTEBOOK.read_text())
    code = [cell for cell in notebook["cells"] if cell["cell_type"] == "code"]
    assert code and all(cell["execution_count"] for cell in code) and all(cell["outputs"] for cell in code)
    assert "v_max = 0.2463 m/s" in _text(notebook) and "T = 2.000 s" in _text(notebook)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_notebook_runs(monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    from docs.examples.make_notebook import build, run

    monkeypatch.setenv("QUADSYM_COMPILE_NOTICE", "0")
    executed = run(build())
    errors = [o for cell in executed.cells for o in cell.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, errors
    text = _text(nbformat.from_dict(executed))
    assert "v_max = 0.2463 m/s" in text and "energy conservation" in text
    assert "Optimum(v_max = 0.224071 at L2 = 0.369214, h = 0.1" in text
