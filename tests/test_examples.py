"""Every script of examples/ runs, and shows what it says it shows."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
NUMBER = r"(-?\d+\.\d+(?:e[-+]\d+)?)"


def _run(script: str, *args: str) -> str:
    """The script's standard output; fails the test on a non-zero exit."""
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def test_every_example_is_tested() -> None:
    tested = {
        "arm_assembly.py",
        "compare_schemes.py",
        "humanoid_reach.py",
        "panda_reach.py",
        "sweep_shelf.py",
    }
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_arm_assembly_passes_its_verdict(tmp_path: Path) -> None:
    out = _run("arm_assembly.py", "--duration", "6", "--html", str(tmp_path / "r.html"))
    assert "verdict: passed" in out
    assert (tmp_path / "r.html").stat().st_size > 1e5


def test_panda_keeps_clear_of_the_box_where_the_unguarded_arm_cuts_in() -> None:
    out = _run("panda_reach.py", "--steps", "1500")
    guarded, unguarded = (float(v) for v in re.findall(rf"clearance to the box {NUMBER} mm", out))
    assert guarded >= 9.0 > 0.0 > unguarded


def test_hqp_and_the_projector_keep_priority_where_weights_trade_it(tmp_path: Path) -> None:
    plot = tmp_path / "residuals.png"
    out = _run("compare_schemes.py", "--steps", "300", "--plot", str(plot))
    rows = {
        line.split()[0]: [float(v) for v in line.split()[2:]]
        for line in out.splitlines()
        if line.split() and line.split()[0] in ("hqp", "projector", "weighted")
    }
    for scheme in ("hqp", "projector"):
        assert max(rows[scheme][:3]) < 1e-9  # limits, position, orientation: met
    assert rows["weighted"][1] > 1e-6 and rows["weighted"][2] > 1e-6  # traded away
    assert min(r[3] for r in rows.values()) > 0.1  # the posture is never met
    assert plot.stat().st_size > 1e4


@pytest.mark.parametrize("steps", ["1500"])
def test_talos_reaches_with_its_feet_held_and_balanced(steps: str) -> None:
    out = _run("humanoid_reach.py", "--steps", steps)
    drift = [float(v) for v in re.findall(rf"_sole_link {NUMBER} mm", out)]
    assert len(drift) == 2 and max(drift) < 0.1
    margin = float(re.search(rf"at least {NUMBER} mm inside", out).group(1))  # type: ignore[union-attr]
    assert margin > 0.0


def test_a_small_sweep_converges_and_names_its_worst_trial(tmp_path: Path) -> None:
    out = _run(
        "sweep_shelf.py", "--trials", "2", "--kinematic", "--duration", "6", "--out", str(tmp_path)
    )
    assert "2 of 2 trials passed their verdict (0 errors)" in out
    command = re.search(r"worst trial: (taskqp run shelf .*)", out)
    assert command is not None and "--kinematic" in command.group(1)
    assert (tmp_path / "trials.csv").read_text().count("\n") == 3  # the header and 2 rows
