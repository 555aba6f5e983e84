"""The README's Python example runs as printed."""

import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_example_runs():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README has no Python example"
    namespace = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)  # the example, as a user would paste it
    assert namespace["res"].F_y.shape == (4, 801) and namespace["sw"].v_max.shape == (31, 3)
    assert namespace["lim"].v == 0.0  # the printed quartic law: no positive limit speed
    assert namespace["laws"].v_max.shape == (2, 2) and namespace["laws"].v_max[1, 0] > 0.2  # septic, paper


def test_readme_optimisation_example_prints_what_it_says():
    block = next(b for b in re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S) if "optimize(" in b)
    namespace = {}
    exec(compile("import quadsym\n" + block, "README.md", "exec"), namespace)
    shown = re.search(r"best\s+# (Optimum\(.*\))", block).group(1)
    assert repr(namespace["best"]) == shown
    assert namespace["best"].scalars["peak_F_A"] <= 1100.0
