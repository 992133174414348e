"""README.md stays short and opens with its two commands: the run, then the tests, in that order in one fresh clone;
it says where a run writes, how to compare it with the committed results and how to regenerate them."""

from __future__ import annotations

import re

MAX_BYTES = 9_000
"""A reader sees the commands and the map in one sitting; the detail lives in docs/running.md and paper.md."""


def test_the_readme_is_short(repo):
    size = len((repo / "README.md").read_bytes())
    assert size <= MAX_BYTES, f"README.md is {size:,} bytes, over {MAX_BYTES:,}: move detail to docs/running.md"


def test_it_opens_with_the_run_then_the_tests(repo):
    block = re.search(r"```bash\n(.*?)```", (repo / "README.md").read_text(), re.DOTALL).group(1)
    run, tests = block.splitlines()
    assert "pip install -e . " in run and run.endswith("&& python replicate.py")
    assert '".[test,cluster]"' in tests and tests.endswith("&& python -m pytest -n auto")


def test_it_says_where_a_run_writes_and_how_to_compare_and_regenerate(repo):
    import replicate

    text = (repo / "README.md").read_text()
    default = replicate.DEFAULT_OUT.relative_to(repo)
    assert f"`{default}/results/`" in text and f"`{default}/figures/`" in text
    assert f"python -m curgen.report --compare {default}" in text
    assert "python replicate.py --out ." in text and "python replicate.py --figures-only --all --out ." in text
