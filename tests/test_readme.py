"""The README's library examples run as written, and its two commands are the CI's."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 2
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102 - our own documentation
    assert namespace["s"].feasible is True


def test_readme_opens_with_the_two_commands_and_ci_runs_the_second():
    first_block = README.read_text().split("```")[1].strip().splitlines()
    assert len(first_block) == 2
    assert "biped-hill reproduce" in first_block[0] and "pytest" in first_block[1]
    ci = (README.parent / ".ci" / "run").read_text()
    assert "sed -n 2p" in ci and "README.md" in ci
