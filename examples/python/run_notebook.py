"""Execute a notebook with a real notebook client (nbclient, a Jupyter kernel), so that an
example notebook cannot rot: any cell that raises fails this script.

    python examples/python/run_notebook.py examples/python/tour.ipynb [--out executed.ipynb]
"""

import argparse
import os
import pathlib
import sys

import nbformat
from nbclient import NotebookClient


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebook")
    ap.add_argument("--out", help="write the executed notebook here")
    ap.add_argument("--timeout", type=int, default=600, help="seconds per cell")
    a = ap.parse_args()
    path = pathlib.Path(a.notebook)
    nb = nbformat.read(path, as_version=4)
    os.environ.setdefault("MPLBACKEND", "Agg")
    client = NotebookClient(nb, timeout=a.timeout, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    if a.out:
        out = pathlib.Path(a.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, out)
        print(f"executed {path} ({len(nb.cells)} cells) into {out}")
    else:
        print(f"executed {path} ({len(nb.cells)} cells)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
