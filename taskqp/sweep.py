"""``taskqp sweep``: Monte-Carlo studies of a scenario over calibration errors.

A sweep runs ``trials`` independent runs of a scenario (``taskqp run shelf`` or
``redundancy``, with the sensor in the loop or ``--kinematic``), each with its own
calibration error: a translation magnitude drawn uniformly in ``calib_trans`` [m], a
rotation magnitude in ``calib_rot`` [deg], and a seed for the directions of the error
(and, with the sensor, for its noise and the plane extraction).

- **The draws.** Trial ``i`` draws its parameters from its own generator,
  ``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))`` (the ``i``-th child of
  ``SeedSequence(seed).spawn``): they depend on the sweep's seed and ``i`` alone, not on
  the back-end, the number of workers, the order in which trials end, or ``trials``.
- **A trial is a ``taskqp run`` command.** Its settings are built from the arguments of
  :meth:`Trial.argv` by the same code as ``taskqp run`` (:func:`taskqp.cli.parser`), so
  the command listed beside a trial replays it alone, exactly.
- **Where trials run.** One process (``workers=1``), a process pool (one worker per core
  by default), or Ray (:func:`run_sweep`'s ``backend="ray"``, the ``cluster`` extra).
- **What is written** into the output folder: ``settings.json`` (before the first trial),
  ``trials.csv`` (a row per trial, appended as each one ends: :data:`COLUMNS`),
  ``summary.json`` (success rate, worst trials, settings, versions), ``success.png`` (the
  success rate over translation × rotation bins, a × where a trial raised) and
  ``final_errors.png``.
- **Resume.** Run again on the same folder, a sweep skips the trials that have a row
  (those recorded with an error are run again); the settings must be the same.
- **Errors.** A trial that raises is recorded with its traceback and the others go on; a
  failed verdict is a result, not an error (see :func:`main` for the exit codes).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import shlex
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import InvalidInput, ToolNotSupported
from .robots import TOOL_ARMS

SCENARIOS = ("shelf", "redundancy")
BACKENDS = ("local", "ray")
SUBTASK_NAMES = ("shelf", "wall1", "wall2")
PAIR_CATEGORIES = ("self", "links_structure", "part_structure")
EXIT_OK = 0
EXIT_TRIAL_ERRORS = 1
MAX_TRIALS = 1_000_000

COLUMNS: tuple[str, ...] = (
    "trial",
    "calib_trans_m",
    "calib_rot_deg",
    "seed",
    "status",  # "ok", or "error": the trial raised (see "error" and "traceback")
    "verdict",  # "passed" or "failed" (empty for an error)
    "failed_checks",  # the verdict's failed checks, ";" between them
    *(f"err_{n}_m" for n in SUBTASK_NAMES),  # largest |final true distance − target|
    *(f"conv_{n}_s" for n in SUBTASK_NAMES),  # empty: never started or not within 0.5 mm
    *(f"clearance_{c}_m" for c in PAIR_CATEGORIES),  # smallest true clearance, capped at 0.1
    "joint_margin_rad",  # smallest margin to a position limit (< 0: past it)
    "velocity_ratio",  # largest |q̇| over its limit
    "shelf_motion_m",  # the shelf's motion after wall 1 starts (empty with --together)
    "lost_at_end",  # planes lost at the end, ";" between them (sensor loop only)
    "lost_steps",  # sub-task steps with a plane lost (sensor loop only)
    "frames",  # depth frames (sensor loop only)
    "wall_s",  # wall time of the trial [s]
    "command",  # the `taskqp run` command that replays the trial alone
    "error",  # the exception, "Type: message"
    "traceback",
)
"""The columns of ``trials.csv``; a cell that does not apply is empty."""

TIMING_COLUMNS = ("wall_s",)
"""The columns that differ between two runs of the same trial."""


@dataclass(frozen=True)
class Interval:
    """A closed range ``[low, high]`` of a calibration error's magnitude.

    Attributes:
        low: Smallest value, >= 0.
        high: Largest value, >= ``low``.
    """

    low: float
    high: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high)):
            raise InvalidInput(f"expected finite bounds, got {self.low}:{self.high}")
        if not 0.0 <= self.low <= self.high:
            raise InvalidInput(
                f"expected LOW:HIGH with 0 <= LOW <= HIGH, got {self.low:g}:{self.high:g}"
            )

    @classmethod
    def parse(cls, text: str) -> Interval:
        """``"LOW:HIGH"`` (or one value, ``"V"`` for ``V:V``)."""
        parts = text.split(":")
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
        if len(values) not in (1, 2):
            raise InvalidInput(f"expected LOW:HIGH (e.g. 0:0.10), got {text!r}")
        return cls(values[0], values[-1])

    def __str__(self) -> str:
        return f"{self.low!r}:{self.high!r}"


@dataclass(frozen=True)
class SweepConfig:
    """What a sweep runs.

    Attributes:
        scenario: ``"shelf"`` or ``"redundancy"``.
        robot: The arm, one of :data:`taskqp.robots.TOOL_ARMS` (``taskqp run --robot``).
        trials: Number of trials.
        calib_trans: Range of the calibration translation's magnitude [m] (a
            ``(low, high)`` pair is taken as an :class:`Interval`).
        calib_rot: Range of the calibration rotation's magnitude [deg] (likewise).
        seed: The sweep's seed (>= 0): draws every trial's parameters.
        kinematic: Known planes, no sensor (``taskqp run --kinematic``).
        noise: ``"none"`` or ``"kinect"`` (sensor loop).
        scheme: ``"hqp"`` or ``"projector"``.
        solver: QP back-end (None: the scheme's default).
        duration: Simulated seconds of each trial (None: the scenario's default).
        together: Start the three sub-tasks together at 0 s.
        activation_mode: ``"held"`` or ``"enabled"``.
        dropout: Fraction of missing depth pixels.
        outliers: Fraction of wild depth pixels.
        resolution: Depth image ``(width, height)`` [px].
        force: Run calibration errors beyond what the sensor can recover (their verdict
            then fails on ``calibration``).
    """

    scenario: str = "shelf"
    robot: str = "lwr4"
    trials: int = 100
    calib_trans: Interval = Interval(0.0, 0.10)
    calib_rot: Interval = Interval(0.0, 10.0)
    seed: int = 0
    kinematic: bool = False
    noise: str = "kinect"
    scheme: str = "hqp"
    solver: str | None = None
    duration: float | None = None
    together: bool = False
    activation_mode: str = "held"
    dropout: float = 0.0
    outliers: float = 0.0
    resolution: tuple[int, int] = (80, 60)
    force: bool = False

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise InvalidInput(
                f"scenario: expected one of {', '.join(SCENARIOS)}, got {self.scenario!r}"
            )
        if self.robot not in TOOL_ARMS:
            raise ToolNotSupported(str(self.robot), TOOL_ARMS)
        if isinstance(self.trials, bool) or not isinstance(self.trials, int):
            raise InvalidInput(f"trials: expected a positive integer, got {self.trials!r}")
        if not 1 <= self.trials <= MAX_TRIALS:
            raise InvalidInput(
                f"trials: expected a positive integer (at most {MAX_TRIALS}), got {self.trials}"
            )
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InvalidInput(f"seed: expected a non-negative integer, got {self.seed!r}")
        for name in ("calib_trans", "calib_rot"):
            value = getattr(self, name)
            if not isinstance(value, Interval):  # a (low, high) pair
                object.__setattr__(self, name, Interval(*value))

    def settings(self) -> dict[str, Any]:
        """The settings a resumed sweep must share (all but ``trials``), as plain data."""
        data = asdict(self)
        del data["trials"]
        data["calib_trans"] = str(self.calib_trans)
        data["calib_rot"] = str(self.calib_rot)
        data["resolution"] = list(self.resolution)
        return data


@dataclass(frozen=True)
class Trial:
    """One trial's parameters.

    Attributes:
        index: Its number in the sweep, from 0.
        calib_trans: Calibration translation [m].
        calib_rot: Calibration rotation [deg].
        seed: The run's ``--seed``: the error's directions, the noise, the extraction.
    """

    index: int
    calib_trans: float
    calib_rot: float
    seed: int

    def argv(self, config: SweepConfig) -> list[str]:
        """The arguments of ``taskqp`` that run this trial alone (``run SCENARIO ...``).

        Floats are written with ``repr``, which reads back as the same float.
        """
        argv = ["run", config.scenario, "--calib-trans", repr(self.calib_trans)]
        argv += ["--calib-rot", repr(self.calib_rot), "--seed", str(self.seed)]
        argv += ["--scheme", config.scheme]
        if config.robot != "lwr4":  # the default arm of taskqp run
            argv += ["--robot", config.robot]
        if config.solver is not None:
            argv += ["--solver", config.solver]
        if config.duration is not None:
            argv += ["--duration", repr(config.duration)]
        if config.together:
            argv.append("--together")
        if config.activation_mode != "held":
            argv += ["--activation-mode", config.activation_mode]
        if config.kinematic:
            argv.append("--kinematic")
        else:
            argv += ["--noise", config.noise]
            if config.dropout:
                argv += ["--dropout", repr(config.dropout)]
            if config.outliers:
                argv += ["--outliers", repr(config.outliers)]
            if tuple(config.resolution) != (80, 60):
                argv += ["--resolution", "{}x{}".format(*config.resolution)]
            if config.force:
                argv.append("--force")
        return argv

    def command(self, config: SweepConfig) -> str:
        """The shell command that replays this trial alone."""
        return shlex.join(["taskqp", *self.argv(config)])


def draw_trials(config: SweepConfig) -> list[Trial]:
    """Every trial's parameters, each from its own child of ``SeedSequence(config.seed)``.

    Trial ``i`` depends on the seed, the ranges and ``i`` only: a sweep of more trials
    begins with the same ones.
    """
    trials = []
    for i in range(config.trials):
        rng = np.random.default_rng(np.random.SeedSequence(config.seed, spawn_key=(i,)))
        t = float(rng.uniform(config.calib_trans.low, config.calib_trans.high))
        r = float(rng.uniform(config.calib_rot.low, config.calib_rot.high))
        trials.append(Trial(i, t, r, int(rng.integers(0, 2**31))))
    return trials


def _run_args(config: SweepConfig, trial: Trial) -> argparse.Namespace:
    """The parsed ``taskqp run`` arguments of a trial."""
    from . import cli

    return cli.parser().parse_args(trial.argv(config))


def trial_config(config: SweepConfig, trial: Trial) -> Any:
    """The run's settings (a ``KinematicConfig`` or ``SensingConfig``), as ``taskqp run``'s."""
    from . import cli

    return cli.run_config(_run_args(config, trial))


def run_trial(config: SweepConfig, trial: Trial) -> dict[str, str]:
    """Run one trial and judge it as ``taskqp run`` does; its row of ``trials.csv``.

    An exception of the run is recorded in the row (``status`` ``"error"``, with the
    traceback), not raised: one trial's failure must not stop the sweep.
    """
    from .sims import report, verdict
    from .sims.kinematic import run_kinematic
    from .sims.sensing import SensingConfig, SensingResult, run_sensing

    row = _base_row(config, trial)
    start = time.perf_counter()
    try:  # any exception: it is the trial's result, recorded with its traceback
        run = trial_config(config, trial)
        calibration = None
        result: Any
        if isinstance(run, SensingConfig):
            calibration = verdict.check_calibration(run)
            if calibration.passed is False and not config.force:
                raise InvalidInput(f"calibration error {calibration.detail}")
            result = run_sensing(run)
        else:
            result = run_kinematic(run)
        outcome = verdict.evaluate(result, run.load_robot(), calibration)
    except Exception as exc:
        row["wall_s"] = repr(time.perf_counter() - start)
        row |= {
            "status": "error",
            "error": f"{type(exc).__name__}: {exc}",
            "traceback": traceback.format_exc(),
        }
        return row
    row["wall_s"] = repr(time.perf_counter() - start)
    checks = {c.name: c for c in outcome.checks}
    row |= {
        "status": "ok",
        "verdict": "passed" if outcome.passed else "failed",
        "failed_checks": ";".join(outcome.failed),
        "joint_margin_rad": _cell(checks["joint_limits"].value),
        "velocity_ratio": _cell(checks["velocity_limits"].value),
        "shelf_motion_m": _cell(report.shelf_motion(result)),
    }
    for name, error in result.largest_final_errors().items():  # SUBTASK_NAMES
        row[f"err_{name}_m"] = _cell(error)
        row[f"conv_{name}_s"] = _cell(report.convergence_time(result, name))
    for name in PAIR_CATEGORIES:
        values = result.clearance.get(name)
        row[f"clearance_{name}_m"] = "" if values is None else _cell(float(np.min(values)))
    if isinstance(result, SensingResult):
        row["lost_at_end"] = ";".join(n for n, flags in result.lost.items() if flags[-1])
        row["lost_steps"] = str(sum(int(flags.sum()) for flags in result.lost.values()))
        row["frames"] = str(result.frames)
    return row


def _base_row(config: SweepConfig, trial: Trial) -> dict[str, str]:
    """A trial's row with its parameters and its command, every other cell empty."""
    row = dict.fromkeys(COLUMNS, "")
    row |= {
        "trial": str(trial.index),
        "calib_trans_m": repr(trial.calib_trans),
        "calib_rot_deg": repr(trial.calib_rot),
        "seed": str(trial.seed),
        "command": trial.command(config),
    }
    return row


def _cell(value: float | None) -> str:
    """A float as a CSV cell that reads back exactly; empty for None or NaN."""
    if value is None or math.isnan(value):
        return ""
    return repr(float(value))


def _number(cell: str) -> float:
    """A numeric cell (NaN where empty)."""
    return float(cell) if cell else math.nan


Runner = Callable[[SweepConfig, Trial], dict[str, str]]


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did.

    Attributes:
        rows: Every trial's row (:data:`COLUMNS`), by trial number.
        ran: The trials run this time (the others were in ``trials.csv`` already).
        errors: The trials recorded with an error.
        files: The files written.
        summary: The contents of ``summary.json``.
    """

    rows: list[dict[str, str]]
    ran: list[int]
    errors: list[int]
    files: list[Path]
    summary: dict[str, Any]


def default_workers() -> int:
    """One worker per core this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def run_sweep(
    config: SweepConfig,
    out: str | Path,
    workers: int | None = None,
    backend: str = "local",
    address: str | None = None,
    progress: bool = True,
    runner: Runner = run_trial,
) -> SweepResult:
    """Run the trials of ``config`` not yet in ``out/trials.csv``, then summarize them all.

    Args:
        config: What to run.
        out: The results folder (created if needed).
        workers: Trials run at once (None: one per core; ``1`` with ``"local"``: in this
            process). With Ray and an ``address``, the cluster's resources decide.
        backend: ``"local"`` (a process pool) or ``"ray"``.
        address: Ray's cluster address (``ray.init(address=...)``); None: a local Ray.
        progress: Draw a progress bar (on a terminal only).
        runner: Runs one trial into its row (:func:`run_trial`; a test's stand-in).

    Raises:
        InvalidInput: A bad value, an unwritable ``out``, a calibration range beyond what
            the sensor can recover (without ``force``), or ``out`` holding a sweep of other
            settings (the differences are named).
    """
    from .sims import report

    if backend not in BACKENDS:
        raise InvalidInput(f"backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
    if workers is None:
        workers = default_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInput(f"workers: expected a positive integer, got {workers!r}")
    if address is not None and backend != "ray":
        raise InvalidInput(f"address: expected backend 'ray' with an address, got {backend!r}")
    trials = draw_trials(config)
    check(config, trials)
    folder = Path(out)
    report.check_writable(folder)
    done = _resume(config, folder, trials)
    todo = [t for t in trials if t.index not in done]
    rows = dict(done)
    ran: list[int] = []
    started = time.perf_counter()
    backend_info: dict[str, Any] = {"name": backend, "workers": workers}
    csv_path = folder / "trials.csv"
    with csv_path.open("a", newline="") as stream, _Bar(len(todo), progress) as bar:
        writer = csv.DictWriter(stream, fieldnames=COLUMNS)
        for row in _dispatch(config, todo, workers, backend, address, runner, backend_info):
            writer.writerow(row)
            stream.flush()  # an interrupted sweep resumes from what is on disk
            rows[int(row["trial"])] = row
            ran.append(int(row["trial"]))
            bar.update(row)
    backend_info["wall_s"] = time.perf_counter() - started
    ordered = [rows[t.index] for t in trials]
    _write_rows(csv_path, ordered)
    summary = _summary(config, trials, ordered, backend_info, len(ran))
    files = [folder / "settings.json", csv_path, *_write_results(folder, summary, ordered)]
    errors = [int(r["trial"]) for r in ordered if r["status"] == "error"]
    return SweepResult(ordered, sorted(ran), errors, files, summary)


def check(config: SweepConfig, trials: Sequence[Trial]) -> None:
    """Refuse, before the first trial, what ``taskqp run`` would refuse of every trial.

    The first trial's settings are built (every value checked as ``taskqp run`` checks
    it); with the sensor, the largest error of the ranges must be one the sensor can
    recover (:func:`taskqp.sims.verdict.check_calibration`), unless ``force``.

    Raises:
        InvalidInput: The value, or the calibration bound, and what was expected.
    """
    from .sims import verdict
    from .sims.sensing import SensingConfig

    first = trials[0]
    trial_config(config, first)
    worst = Trial(first.index, config.calib_trans.high, config.calib_rot.high, first.seed)
    run = trial_config(config, worst)
    if isinstance(run, SensingConfig) and not config.force:
        calibration = verdict.check_calibration(run)
        if calibration.passed is False:
            raise InvalidInput(
                f"calib ranges: expected errors the sensor can recover; the largest, "
                f"{calibration.detail}; --force runs them anyway (their verdict then fails)"
            )


def _resume(config: SweepConfig, folder: Path, trials: Sequence[Trial]) -> dict[int, dict]:
    """The rows already in ``folder`` of this sweep (trials recorded with an error left out).

    Writes ``settings.json`` for a new sweep; checks it, and ``trials.csv``, for an old
    one, and rewrites ``trials.csv`` with its complete rows only (an interrupted write
    can leave half a row).

    Raises:
        InvalidInput: The folder holds a sweep of other settings, or rows that are not
            this sweep's (more trials, other parameters, other columns).
    """
    settings_path = folder / "settings.json"
    csv_path = folder / "trials.csv"
    settings = config.settings()
    if not settings_path.exists():
        if csv_path.exists():
            raise InvalidInput(
                f"out: {str(csv_path)!r} exists without settings.json: expected a folder "
                "of one sweep (or a new one)"
            )
        settings_path.write_text(
            json.dumps({"settings": settings, "versions": versions()}, indent=2) + "\n"
        )
        _write_rows(csv_path, [])
        return {}
    written = json.loads(settings_path.read_text())
    stored = written["settings"]
    changed = [
        f"{name} {version} there, {versions().get(name)} here"
        for name, version in written.get("versions", {}).items()
        if versions().get(name) != version
    ]
    if changed:  # the settings decide the trials; a version change may move their results
        print(
            f"taskqp sweep: warning: resuming with other versions ({'; '.join(changed)})",
            file=sys.stderr,
        )
    mismatch = [
        f"{name} {stored.get(name)!r} there, {value!r} here"
        for name, value in settings.items()
        if stored.get(name) != value
    ]
    if mismatch:
        raise InvalidInput(
            f"out: {str(folder)!r} holds a sweep of other settings ({'; '.join(mismatch)}): "
            "expected the same settings to resume it, or another --out"
        )
    rows = _read_rows(csv_path)
    by_index = {t.index: t for t in trials}
    done: dict[int, dict] = {}
    for row in rows:
        index = int(row["trial"])
        trial = by_index.get(index)
        if trial is None:
            raise InvalidInput(
                f"trials: {str(csv_path)!r} holds trial {index}: expected --trials > {index} "
                f"to resume it (got {len(trials)})"
            )
        drawn = (repr(trial.calib_trans), repr(trial.calib_rot), str(trial.seed))
        if (row["calib_trans_m"], row["calib_rot_deg"], row["seed"]) != drawn:
            raise InvalidInput(
                f"out: trial {index} of {str(csv_path)!r} has other parameters than this "
                "sweep draws: expected a trials.csv written by this sweep"
            )
        if row["status"] == "ok":
            done[index] = row
    _write_rows(csv_path, [done[i] for i in sorted(done)])
    return done


def _read_rows(path: Path) -> list[dict[str, str]]:
    """The complete rows of ``trials.csv`` (a row cut short by an interrupt is left out)."""
    if not path.exists():
        return []
    with path.open(newline="") as stream:
        reader = csv.DictReader(stream)
        if reader.fieldnames is not None and tuple(reader.fieldnames) != COLUMNS:
            raise InvalidInput(
                f"out: {str(path)!r} has other columns: expected {', '.join(COLUMNS)}"
            )
        return [
            row for row in reader if None not in row.values() and row["status"] in ("ok", "error")
        ]


def _write_rows(path: Path, rows: Iterable[dict[str, str]]) -> None:
    """Write ``trials.csv`` whole (through a temporary file: never half written)."""
    temporary = path.with_suffix(".csv.tmp")
    with temporary.open("w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    temporary.replace(path)


def _dispatch(
    config: SweepConfig,
    todo: Sequence[Trial],
    workers: int,
    backend: str,
    address: str | None,
    runner: Runner,
    info: dict[str, Any],
) -> Iterator[dict[str, str]]:
    """The rows of ``todo``, as the trials end (in any order)."""
    if not todo:
        return
    if backend == "ray":
        yield from _ray(config, todo, workers, address, runner, info)
    elif workers == 1:
        for trial in todo:
            yield runner(config, trial)
    else:
        yield from _pool(config, todo, workers, runner)


def _pool(
    config: SweepConfig, todo: Sequence[Trial], workers: int, runner: Runner
) -> Iterator[dict[str, str]]:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)))
    try:
        futures = {pool.submit(runner, config, trial): trial for trial in todo}
        for future in as_completed(futures):
            try:
                yield future.result()
            except Exception as exc:  # the worker died (a crash, out of memory)
                yield _lost(config, futures[future], exc)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _ray(
    config: SweepConfig,
    todo: Sequence[Trial],
    workers: int,
    address: str | None,
    runner: Runner,
    info: dict[str, Any],
) -> Iterator[dict[str, str]]:
    try:
        import ray
    except ImportError:
        raise InvalidInput(
            "backend 'ray': expected ray installed (pip install 'taskqp[cluster]')"
        ) from None
    started = time.perf_counter()
    ours = not ray.is_initialized()
    if ours:
        if address is None:  # a local Ray of `workers` CPUs
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    info["ray_version"] = ray.__version__
    info["ray_startup_s"] = time.perf_counter() - started
    info["ray_cpus"] = ray.cluster_resources().get("CPU")
    remote = ray.remote(num_cpus=1)(runner)
    try:
        pending = {remote.remote(config, trial): trial for trial in todo}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            trial = pending.pop(ready[0])
            try:
                yield ray.get(ready[0])
            except Exception as exc:  # the worker died (a crash, out of memory)
                yield _lost(config, trial, exc)
    finally:
        if ours:
            ray.shutdown()


def _lost(config: SweepConfig, trial: Trial, exc: BaseException) -> dict[str, str]:
    """The row of a trial whose worker died: an error, with the exception's traceback."""
    return _base_row(config, trial) | {
        "status": "error",
        "error": f"{type(exc).__name__}: {exc}",
        "traceback": "".join(traceback.format_exception(exc)),
    }


class _Bar:
    """The sweep's progress bar over trials (tqdm: on a terminal only), with the errors."""

    def __init__(self, total: int, enabled: bool) -> None:
        from tqdm import tqdm

        self.errors = 0
        self.bar = tqdm(total=total, unit="trial", disable=None if enabled else True)

    def update(self, row: dict[str, str]) -> None:
        if row["status"] == "error":
            self.errors += 1
            self.bar.set_postfix(errors=self.errors)
        self.bar.update(1)

    def __enter__(self) -> _Bar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.bar.close()


def versions() -> dict[str, str]:
    """The versions of what a trial's result depends on."""
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in ("taskqp", "numpy", "mujoco", "pin", "daqp", "qpsolvers", "coal"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


def _max_error(row: dict[str, str]) -> float:
    """A row's largest final error over its sub-tasks [m] (NaN if any is missing)."""
    values = [_number(row[f"err_{n}_m"]) for n in SUBTASK_NAMES]
    return math.nan if any(math.isnan(v) for v in values) else max(values)


def _bins(interval: Interval, count: int) -> np.ndarray:
    """``count`` equal bins over the interval (one, if it is a single value)."""
    if interval.high == interval.low:
        return np.array([interval.low, interval.high])
    return np.linspace(interval.low, interval.high, count + 1)


def _bin_of(edges: np.ndarray, value: float) -> int:
    return int(np.clip(np.searchsorted(edges, value, side="right") - 1, 0, edges.size - 2))


def _success_grid(
    config: SweepConfig, rows: Sequence[dict[str, str]], count: int = 5
) -> dict[str, Any]:
    """Trials and passed trials (errors left out) per translation × rotation bin."""
    t_edges, r_edges = _bins(config.calib_trans, count), _bins(config.calib_rot, count)
    trials = np.zeros((t_edges.size - 1, r_edges.size - 1), dtype=int)
    passed = np.zeros_like(trials)
    for row in rows:
        if row["status"] != "ok":
            continue
        i = _bin_of(t_edges, float(row["calib_trans_m"]))
        j = _bin_of(r_edges, float(row["calib_rot_deg"]))
        trials[i, j] += 1
        passed[i, j] += row["verdict"] == "passed"
    return {
        "translation_edges_m": t_edges.tolist(),
        "rotation_edges_deg": r_edges.tolist(),
        "trials": trials.tolist(),  # [translation bin][rotation bin]
        "passed": passed.tolist(),
    }


def _summary(
    config: SweepConfig,
    trials: Sequence[Trial],
    rows: Sequence[dict[str, str]],
    backend: dict[str, Any],
    ran: int,
    worst: int = 10,
) -> dict[str, Any]:
    """``summary.json``: counts, success rate, worst trials, settings, versions (strict JSON)."""
    ok = [r for r in rows if r["status"] == "ok"]
    passed = [r for r in ok if r["verdict"] == "passed"]
    failed_checks: dict[str, int] = {}
    for row in ok:
        for name in filter(None, row["failed_checks"].split(";")):
            failed_checks[name] = failed_checks.get(name, 0) + 1
    # the worst: the largest final error first (a NaN error, the worst of all)
    ranked = sorted(ok, key=lambda r: -math.inf if math.isnan(e := _max_error(r)) else -e)
    walls = [float(r["wall_s"]) for r in rows if r["wall_s"]]

    def brief(row: dict[str, str]) -> dict[str, Any]:
        return {
            "trial": int(row["trial"]),
            "calib_trans_m": float(row["calib_trans_m"]),
            "calib_rot_deg": float(row["calib_rot_deg"]),
            "seed": int(row["seed"]),
            "verdict": row["verdict"] or None,
            "failed_checks": list(filter(None, row["failed_checks"].split(";"))),
            "max_error_m": _finite(_max_error(row)) if row["status"] == "ok" else None,
            "error": row["error"] or None,
            "command": row["command"],
        }

    return {
        "trials": len(trials),
        "ran_this_time": ran,
        "ok": len(ok),
        "errors": len(rows) - len(ok),
        "passed": len(passed),
        "success_rate": len(passed) / len(ok) if ok else None,
        "failed_checks": failed_checks,
        "worst_max_error_m": _finite(_max_error(ranked[0])) if ranked else None,
        "worst": [brief(r) for r in ranked[:worst]],
        "trials_with_errors": [brief(r) for r in rows if r["status"] == "error"],
        "success_by_bin": _success_grid(config, rows),
        "trial_wall_s": {
            "median": float(np.median(walls)) if walls else None,
            "max": max(walls) if walls else None,
        },
        "backend": backend,
        "settings": config.settings() | {"trials": config.trials},
        "versions": versions(),
    }


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _write_results(
    folder: Path, summary: dict[str, Any], rows: Sequence[dict[str, str]]
) -> list[Path]:
    """``summary.json``, ``success.png`` and ``final_errors.png``; their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = folder / "summary.json"
    path.write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")
    files = [path]

    grid = summary["success_by_bin"]
    trials = np.array(grid["trials"], dtype=float)
    passed = np.array(grid["passed"], dtype=float)
    rate = np.divide(passed, trials, out=np.full_like(trials, np.nan), where=trials > 0)
    t_edges = np.array(grid["translation_edges_m"]) * 100.0
    r_edges = np.array(grid["rotation_edges_deg"])
    if t_edges[0] == t_edges[-1]:  # a single value: a bin 1 mm wide
        t_edges = t_edges + np.array([-0.05, 0.05])
    if r_edges[0] == r_edges[-1]:
        r_edges = r_edges + np.array([-0.05, 0.05])
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    mesh = ax.pcolormesh(r_edges, t_edges, rate, vmin=0.0, vmax=1.0, cmap="RdYlGn")
    for i in range(trials.shape[0]):
        for j in range(trials.shape[1]):
            if trials[i, j]:
                ax.text(
                    0.5 * (r_edges[j] + r_edges[j + 1]),
                    0.5 * (t_edges[i] + t_edges[i + 1]),
                    f"{int(passed[i, j])}/{int(trials[i, j])}",
                    ha="center",
                    va="center",
                    fontsize=8,
                )
    fig.colorbar(mesh, ax=ax, label="success rate")
    raised = summary["trials_with_errors"]  # no verdict: each marked where it was drawn
    if raised:
        ax.plot(
            [t["calib_rot_deg"] for t in raised],
            [t["calib_trans_m"] * 100.0 for t in raised],
            "kx",
            markersize=8,
            label="raised (no verdict)",
        )
        ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.12), frameon=False)
    ax.set_xlabel("calibration rotation [deg]")
    ax.set_ylabel("calibration translation [cm]")
    title = f"verdict passed: {summary['passed']} / {summary['ok']} trials"
    ax.set_title(title + (f", {len(raised)} more raised (×)" if raised else ""))
    path = folder / "success.png"
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    files.append(path)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    errors = {
        n: np.array([_number(r[f"err_{n}_m"]) * 1e3 for r in rows if r["status"] == "ok"])
        for n in SUBTASK_NAMES
    }
    finite = np.concatenate([e[np.isfinite(e)] for e in errors.values()])
    positive = finite[finite > 0]
    if positive.size:
        low, high = positive.min(), max(positive.max(), 1.0)
        edges = np.logspace(np.log10(low) - 0.05, np.log10(high) + 0.05, 30)
        for name, values in errors.items():
            ax.hist(values[np.isfinite(values)], bins=edges.tolist(), histtype="step", label=name)
        ax.set_xscale("log")
        ax.axvline(1.0, color="k", linestyle=":", label="verdict's 1 mm")
        ax.legend()
    ax.set_xlabel("largest |final true distance - target| [mm]")
    ax.set_ylabel("trials")
    path = folder / "final_errors.png"
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    files.append(path)
    return files


def _interval(text: str) -> Interval:
    try:
        return Interval.parse(text)
    except InvalidInput as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``taskqp sweep`` to the ``taskqp`` command's subparsers; the new parser."""
    from .cli import HelpFormatter, at_least, parse_duration, parse_resolution, parse_seed

    positive = at_least(1, "a positive integer")

    p = subparsers.add_parser(
        "sweep",
        help="Monte-Carlo trials of a scenario over calibration errors, local or on Ray",
        description="Run trials of a scenario, each with a calibration error drawn in the "
        "ranges; write trials.csv, summary.json and plots into --out. Re-run the same "
        "command to resume.",
        epilog="exit codes: 0 every trial ran (whatever its verdict), 1 a trial raised an "
        "error (recorded in trials.csv), 2 bad input or an error (named), 130 interrupted "
        "(re-run the same command to resume)",
        formatter_class=HelpFormatter,
    )
    p.add_argument("scenario", choices=SCENARIOS, help="the scenario, as in taskqp run")
    p.add_argument("--robot", default="lwr4", choices=TOOL_ARMS, help="the arm, as in taskqp run")
    p.add_argument("--trials", type=positive, default=100, help="number of trials")
    p.add_argument(
        "--calib-trans",
        type=_interval,
        default="0:0.10",
        help="range of the calibration translation LOW:HIGH [m]",
    )
    p.add_argument(
        "--calib-rot",
        type=_interval,
        default="0:10",
        help="range of the calibration rotation LOW:HIGH [deg]",
    )
    p.add_argument(
        "--seed", type=parse_seed, default=0, help="draws every trial's parameters (>= 0)"
    )
    p.add_argument(
        "--scheme", default="hqp", choices=["hqp", "projector"], help="the control scheme"
    )
    p.add_argument("--solver", default=None, help="QP back-end (default: the scheme's)")
    p.add_argument(
        "--noise", default="kinect", choices=["none", "kinect"], help="depth noise model"
    )
    p.add_argument("--dropout", type=float, default=0.0, help="missing depth pixels, 0–1")
    p.add_argument("--outliers", type=float, default=0.0, help="wild depth pixels, 0–1")
    p.add_argument(
        "--resolution",
        type=parse_resolution,
        default="80x60",
        help="depth image WxH (up to 320x240)",
    )
    p.add_argument(
        "--duration",
        type=parse_duration,
        default=None,
        help="simulated seconds of each trial (default: 10 for redundancy, 6 for shelf)",
    )
    p.add_argument(
        "--activation-mode", default="held", choices=["held", "enabled"], help="see taskqp run"
    )
    p.add_argument("--together", action="store_true", help="start the three sub-tasks at 0 s")
    p.add_argument("--kinematic", action="store_true", help="known planes, no sensor")
    p.add_argument(
        "--force",
        action="store_true",
        help="run calibration errors beyond what the sensor can recover (their verdict fails)",
    )
    p.add_argument(
        "--workers",
        type=positive,
        default=None,
        help="trials at once (default: one per core; 1 runs them in this process)",
    )
    p.add_argument("--backend", default="local", choices=BACKENDS, help="process pool, or Ray")
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address for ray.init (default: start a local Ray); --backend ray only",
    )
    p.add_argument("--out", default="results/sweep", help="results folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=main)
    return p


def config_from_args(args: argparse.Namespace) -> SweepConfig:
    """The sweep's settings from ``taskqp sweep``'s arguments."""
    return SweepConfig(
        scenario=args.scenario,
        robot=args.robot,
        trials=args.trials,
        calib_trans=args.calib_trans,
        calib_rot=args.calib_rot,
        seed=args.seed,
        kinematic=args.kinematic,
        noise=args.noise,
        scheme=args.scheme,
        solver=args.solver,
        duration=args.duration,
        together=args.together,
        activation_mode=args.activation_mode,
        dropout=args.dropout,
        outliers=args.outliers,
        resolution=tuple(args.resolution),
        force=args.force,
    )


def main(args: argparse.Namespace) -> int:
    """``taskqp sweep``: run the trials, print the summary; the exit code.

    0: every trial ran, whatever its verdict (a failed verdict is the sweep's result: the
    success rate counts it); 1: at least one trial raised (its row holds the traceback).
    Bad input raises :class:`~taskqp.exceptions.InvalidInput` (``taskqp`` exits 2).
    """
    config = config_from_args(args)
    source = "known planes" if config.kinematic else f"depth sensor, {config.noise} noise"
    print(
        f"taskqp sweep {config.scenario}: {config.trials} trials ({config.scheme}, {source}), "
        f"calibration {config.calib_trans} m x {config.calib_rot} deg, seed {config.seed}"
    )
    try:
        outcome = run_sweep(
            config, args.out, args.workers, args.backend, args.address, not args.quiet
        )
    except KeyboardInterrupt:
        print(
            f"taskqp sweep: interrupted; the trials that ended are in {args.out}/trials.csv: "
            "run the same command to resume",
            file=sys.stderr,
        )
        raise
    s = outcome.summary
    rate = "-" if s["success_rate"] is None else f"{100 * s['success_rate']:.1f} %"
    print(
        f"{s['trials']} trials ({len(outcome.ran)} run now): {s['passed']} passed, "
        f"{s['ok'] - s['passed']} failed their verdict, {s['errors']} errors; "
        f"success rate {rate}"
    )
    if s["failed_checks"]:
        print("failed checks: " + ", ".join(f"{k} {v}" for k, v in s["failed_checks"].items()))
    for entry in s["worst"][:5]:
        error = entry["max_error_m"]
        text = "-" if error is None else f"{error * 1e3:.3f} mm"
        print(f"  worst: trial {entry['trial']}, {text}, {entry['verdict']}: {entry['command']}")
    for entry in s["trials_with_errors"]:
        print(f"  error: trial {entry['trial']}: {entry['error']}", file=sys.stderr)
    print(f"wrote {', '.join(str(f) for f in outcome.files)}")
    return EXIT_TRIAL_ERRORS if outcome.errors else EXIT_OK
