"""Write the Figure 2 curves the static teaching panel compares a reader with (a classic script).

    python tools/book/figure2_data.py results/fig2 book/_vendor/explorables/normlab-figure2.js

The colours are normlab.views.style's mixture colours (one per mixture, from pure demonstration to
pure evaluation), so the panel's comparison reads like Figure 2 in chapter 8.
"""

import sys
from pathlib import Path

from normlab.views.static import figure2_reference, figure2_script
from normlab.views.style import mixture_colour


def main(results: str, out: str) -> None:
    mixtures = figure2_reference(results)["mixtures"]
    colours = [mixture_colour(i, len(mixtures)) for i in range(len(mixtures))]
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(figure2_script(results, colours))
    print(f"wrote {path} ({path.stat().st_size // 1024} KB)")


if __name__ == "__main__":
    main(*sys.argv[1:])
