"""The public surface: exports, the error hierarchy, and the README's first example."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

import taskqp as tq

README = Path(__file__).resolve().parents[1] / "README.md"


def test_star_import_exposes_all() -> None:
    """``from taskqp import *`` gives exactly ``__all__``, and every name exists."""
    namespace: dict[str, object] = {}
    exec("from taskqp import *", namespace)
    exported = {k for k in namespace if not k.startswith("__")}
    assert exported == {n for n in tq.__all__ if not n.startswith("__")}
    for module in (tq.tasks, tq.schemes, tq.robots):
        for name in module.__all__:
            assert hasattr(module, name), f"{module.__name__}.{name}"


def test_every_error_derives_from_the_root() -> None:
    """All exported exception classes derive from TaskQPError."""
    errors = [getattr(tq, n) for n in tq.__all__ if n.endswith(("Error", "Failed"))]
    errors += [tq.InvalidFrame, tq.InvalidShape, tq.InvalidPlane, tq.UnknownRobot]
    for cls in errors:
        assert issubclass(cls, tq.TaskQPError), cls


def test_readme_first_example_runs_and_converges(capsys) -> None:
    """The README's first example runs as written and its plane task converges."""
    code = re.search(r"```python\n(.*?)```", README.read_text(), re.S)
    assert code is not None
    namespace: dict[str, object] = {}
    exec(code.group(1), namespace)
    stack = namespace["stack"]
    robot = namespace["robot"]
    error = stack.levels[1][0].error(robot)  # type: ignore[attr-defined]
    assert np.max(np.abs(error)) < 0.09 * np.exp(-5.0) * 1.2  # 9 cm at start, λ = 5, 1 s
    assert "optimal" in capsys.readouterr().out
