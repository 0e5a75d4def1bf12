"""docs/python.md's examples run as they are written, so they cannot rot:
its ```python blocks, in order, in one namespace, from the checkout's root
(the examples' paths are relative to it)."""

import re

from conftest import ROOT


def test_the_worked_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "docs" / "python.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 5
    monkeypatch.chdir(ROOT)
    namespace = {"__name__": "__docs__", "OUT": str(tmp_path)}
    for i, block in enumerate(blocks):
        code = block.replace('"out/', f'"{tmp_path}/')
        exec(compile(code, f"docs/python.md block {i + 1}", "exec"), namespace)
    assert (tmp_path / "path.png").stat().st_size > 10_000
