"""Write the Figure 2 curves the static teaching panel compares a reader with (a classic script).

    python tools/figure2_data.py results/fig2 book/_vendor/normlab/normlab-figure2.js

The colours are those of normlab.figures (one per mixture, from pure demonstration to pure
evaluation), so the panel's comparison reads like the figure in chapter 8.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.colors import to_hex  # noqa: E402

from normlab.figures import _mixture_colors  # noqa: E402
from normlab.static import figure2_reference, figure2_script  # noqa: E402


def main(results: str, out: str) -> None:
    mixtures = figure2_reference(results)["mixtures"]
    colours = [to_hex(c) for c in _mixture_colors(mixtures).values()][: len(mixtures)]
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(figure2_script(results, colours))
    print(f"wrote {path} ({path.stat().st_size // 1024} KB)")


if __name__ == "__main__":
    main(*sys.argv[1:])
