"""The Python examples in README.md run as written."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_examples_run(capsys):
    """Every ```python block of the README executes without error and prints what it says it prints."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README.md has no Python example"
    namespace = {}  # one session: later examples build on earlier ones
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)
    # The example pushes 4 N towards the base for ~1.8 s at D = 20 N s/m: the printed x is well below
    # the start (about 0.77 m).
    printed = capsys.readouterr().out.splitlines()
    x = float(printed[0].strip().strip("[]").split()[0])
    assert x < 0.77 - 0.3
    # The guide example builds a valid command with its two regions and the secondary task.
    approach = namespace["approach"]
    assert len(approach.regions) == 2 and approach.null_space is not None
    # The task of one's own: the operator reaches the path's start, the policy switches onto the path.
    assert printed[-1] == "['free', 'on path']"
    logs = namespace["logs"]
    assert logs["s"][-1] > 0.02  # the proxy took the tool along the path
