"""Writes docs/examples/design-study.ipynb and runs it, so that it is committed with
its outputs: ``python docs/examples/make_notebook.py`` (``make notebook``)."""

from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent

CELLS = [
    (
        "markdown",
        "# A design study with quadsym\n\nThe paper's robot reproduced, the swing laws compared, a small "
        "design sweep, the best design under a motor limit, the motors sized, and the machine animated.",
    ),
    (
        "code",
        "import numpy as np\n\nimport quadsym\n\nrobot = quadsym.Robot.paper()\ngait = quadsym.Gait(v=0.12, "
        'swing_z="septic")\nresult = quadsym.solve(robot, gait, np.linspace(0, 8, 801))\nresult',
    ),
    ("markdown", "## The paper's statement 1\n\nAt 0.12 m/s one phase lasts 2 s and the period is 8 s."),
    ("code", 'print(f"T = {result.T:.3f} s, tau = {result.tau:.3f} s")'),
    (
        "markdown",
        "## Swing laws and the limit speed\n\nThe exact limit speed for each pair of named swing laws at "
        "a 5 cm clearance.",
    ),
    (
        "code",
        'for swing_x in ("paper", "quintic"):\n    for swing_z in ("quartic", "septic"):\n        '
        "limit = quadsym.limit_speed(robot, quadsym.Gait(swing_x=swing_x, swing_z=swing_z))\n        "
        'print(f"{swing_x:8} {swing_z:8} v_max = {limit.v:.4f} m/s  ({limit.reason})")',
    ),
    ("markdown", "## A small sweep\n\nLimit speed and cost of transport over body height and link length."),
    (
        "code",
        'sweep = quadsym.sweep(robot, gait, {"h": [0.14, 0.15, 0.16], "L2": [0.42, 0.45]})\n'
        'sweep.to_dataframe()[["h", "L2", "v_max", "cost_of_transport", "min_N_settled"]]',
    ),
    (
        "markdown",
        "## The best design under a motor limit\n\nThe fastest robot, over link length and body height, whose "
        "vertical motors stay under 1100 N.",
    ),
    (
        "code",
        'best = quadsym.optimize(\n    robot,\n    gait,\n    bounds={"L2": (0.30, 0.60), "h": (0.10, 0.22)},\n'
        '    maximize="v_max",\n    subject_to={"peak_F_A": 1100.0},\n)\n'
        "print(best)\nprint(f\"peak F_A there: {best.scalars['peak_F_A']:.1f} N\")\n"
        'print("best feasible v_max after generations 1, 10, 20 and the polish:", best.history[[0, 9, 19, -1]])',
    ),
    ("markdown", "## Motors\n\nWork, peaks and cost of transport of the eight slider motors over one period."),
    (
        "code",
        'work = quadsym.energy(robot, gait)\nprint(work)\nprint("net work of all motors:", '
        'work.net_work.sum(), "J (energy conservation)")',
    ),
    ("markdown", "## The walking machine\n\nOne period, two frames per second."),
    (
        "code",
        "from IPython.display import Image\n\nfrom quadsym.present.animation import animate\n\n"
        "Image(data=animate(robot, gait, fps=2.0))",
    ),
]


def build() -> nbformat.NotebookNode:
    notebook = nbformat.v4.new_notebook()
    for kind, text in CELLS:
        make = nbformat.v4.new_markdown_cell if kind == "markdown" else nbformat.v4.new_code_cell
        notebook.cells.append(make(text))
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return notebook


def run(notebook: nbformat.NotebookNode, timeout: int = 600) -> nbformat.NotebookNode:
    NotebookClient(
        notebook, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": str(HERE)}}
    ).execute()
    return notebook


if __name__ == "__main__":
    nbformat.write(run(build()), HERE / "design-study.ipynb")
