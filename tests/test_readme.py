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


def test_the_quick_start_says_what_does_walk(capsys):
    """make run ends with the quartic law's "cannot be walked"; its last line names what
    does walk, with the septic law's limit speed as limit_speed gives it."""
    import quadsym
    from quadsym.present.table import SEPTIC_V_MAX, main

    main()
    text = capsys.readouterr().out
    exact = quadsym.limit_speed(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")).v
    assert f"{exact:.4f}" == f"{SEPTIC_V_MAX:.4f}"
    assert (
        "cannot be walked" in text
        and f"what walks: the septic swing height law (--swing-z septic) has v_max = {SEPTIC_V_MAX} m/s" in text
    )
    assert '"Reproducing the paper" (statement 5)' in text and "## Reproducing the paper" in README.read_text()
