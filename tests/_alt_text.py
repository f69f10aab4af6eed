"""What the notebook tests and the built-page tests both mean by an alt text that says nothing.

tests/ is on ``sys.path`` for every test (its conftest.py puts it there), tests/browser/ included.
"""

from __future__ import annotations

import re

#: An alt text that is only a file name: what myst-nb writes for a picture whose cell sets no alt
#: (a hash such as ``0f3a.png``), and what a screen reader then reads out.
FILE_NAME_ALT = re.compile(r"^[\w.-]*\.(png|jpe?g|gif|svg|webp)$", re.I)
