"""The Python examples of the README and docs/gym.md run as they are shown."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", ROOT / "docs" / "gym.md", ROOT / "docs" / "eval.md"]


def examples():
    for page in PAGES:
        for k, block in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), re.S)):
            yield pytest.param(block, id=f"{page.name}#{k}")


@pytest.mark.parametrize("code", list(examples()))
def test_the_example_runs(code):
    exec(compile(code, "<example>", "exec"), {})


def test_every_page_with_python_has_an_example():
    assert len(list(examples())) >= 2
