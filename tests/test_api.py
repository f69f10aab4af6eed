import re
from pathlib import Path

import normlab as nl


def test_public_names_import():
    for name in nl.__all__:
        assert hasattr(nl, name), name
    assert len(set(nl.__all__)) == len(nl.__all__)


def test_readme_example_runs():
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = re.search(r"## API at a glance.*?```python\n(.*?)```", readme, re.S)
    assert block, "README lacks the API example"
    namespace: dict = {}
    exec(compile(block.group(1), "README.md", "exec"), namespace)
    assert 0.0 <= float(namespace["gs"]) <= 1.0
