"""Reports of a benchmark run and of the robustness study: side-by-side tables and JSON records.

Their drawings are in :mod:`linescan.figures.benchmark` and :mod:`linescan.figures.robustness`.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Protocol, TextIO

from linescan.cameras import K213, camera_by_name
from linescan.evaluation.benchmark import (
    GROUPS,
    PAPER_TABLE2,
    TABLE2_METRICS,
    TRUE_EXTENTS,
    BenchmarkResult,
    Record,
    camera_dataset,
)
from linescan.evaluation.robustness import ROBUSTNESS_METRICS, RobustnessResult
from linescan.files import atomic_write
from linescan.paper import TABLE_2_METHOD_TITLES, TABLE_2_METRIC_TITLES, TABLE_2_TITLE
from linescan.perception.registry import BEST_METHOD, PAPER_METHODS

__all__ = [
    "METHOD_TITLES",
    "METRIC_TITLES",
    "ROBUSTNESS_TITLES",
    "TABLE2_EXTRA",
    "HasRecords",
    "print_benchmark",
    "print_robustness",
    "print_rows",
    "write_json",
    "write_records",
]


class HasRecords(Protocol):
    """A study's result: anything with the records it measured."""

    records: list[Record]


#: Column titles of the paper's Table 2.
METHOD_TITLES = {
    **TABLE_2_METHOD_TITLES,
    "pixelnet": "PixelNet\n110 frames",
    "pixelnet-sim": "PixelNet\nsimulated",
}

#: Methods of this library printed in Table 2 beside the paper's columns: the pixel network fitted
#: on the paper's 110 frames (regime 1) and the one trained on simulated frames (regime 2).
TABLE2_EXTRA = ("pixelnet", "pixelnet-sim")

#: Row titles of the paper's Table 2.
METRIC_TITLES = TABLE_2_METRIC_TITLES

#: Titles of the robustness study's metrics.
ROBUSTNESS_TITLES = {
    "ball_presence": "Ball presence/absence",
    "ball_location": "Ball location",
    "pixel_accuracy": "Pixel accuracy",
}

#: Short column titles of the other tables.
SHORT_TITLES = {
    "ball_presence": "ball pres.",
    "ball_location": "ball loc.",
    "rate": "rate",
    "goal_presence": "goal pres.",
    "goal_location": "goal loc.",
    "distance_class": "dist. class",
    "pixel_accuracy": "pixel acc.",
    "f1_wall": "F1 wall",
    "f1_ball": "F1 ball",
    "f1_goal": "F1 goal",
    "f1_robot": "F1 robot",
    "robot_presence": "robot pres.",
    "ball_distance_error": "dist. err\ncm",
    "ball_distance_given": "dist.\ngiven",
}

_SECOND_TABLE = (
    "ball_presence",
    "ball_location",
    "rate",
    "pixel_accuracy",
    "f1_wall",
    "f1_ball",
    "f1_goal",
    "goal_presence",
    "goal_location",
    "distance_class",
    "ball_distance_error",
    "ball_distance_given",
)


def _fmt(value: float | None, digits: int = 1) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return f"{value:.{digits}f}"


def _value_cell(
    result: BenchmarkResult, method: str, metric: str, dataset: str, seed: int | None = None
) -> str:
    """One table cell: the record's value, or a dash where there is none."""
    rec = result.find(method, metric, dataset, seed)
    return _fmt(None if rec is None else rec.value)


def _cell(result: BenchmarkResult, method: str, metric: str) -> str:
    lines = []
    mean = result.find(method, metric, "paper-test")
    if mean is not None:
        lines.append(f"{_fmt(mean.value)} ± {_fmt(mean.sd)}")
    large = result.find(method, metric, "large-test", result.config.large_seed)
    if large is not None:
        lines.append(f"{_fmt(large.value)} [{_fmt(large.low)}–{_fmt(large.high)}]")
    paper = PAPER_TABLE2.get(metric, {}).get(method)
    if paper is not None:
        lines.append(f"paper {paper:.0f}")
    return "\n".join(lines)


def _console(stream: TextIO):
    from rich.console import Console

    width = None if stream.isatty() else 200
    return Console(file=stream, width=width, highlight=False, soft_wrap=False)


def print_benchmark(result: BenchmarkResult, stream: TextIO | None = None) -> None:
    """Print the paper's Table 2 side by side with ours, and the tables of everything else.

    Four tables, in order: Table 2 (the paper's methods, where any ran), every recogniser on
    every metric, and with a large-test where each fails, by scene group and by failure mode;
    then the opponent table and, where other line cameras ran, the camera table.

    Parameters
    ----------
    result : BenchmarkResult
        What :func:`~linescan.evaluation.benchmark.run_benchmark` returned.
    stream : file-like, optional
        Where to print (default standard output).
    """
    console = _console(stream or sys.stdout)
    for table in (_table_2(result), _every_metric_table(result)):
        if table is not None:
            console.print(table)
    _print_true_extents(result, console)
    by_scene = _by_scene_table(result)
    if by_scene is not None:
        console.print(by_scene)
    if result.config.large_n:
        _print_failures(result, console)
        seed = result.config.large_seed
        if result.find(result.config.methods[0], "ball_location", "opponent-test", seed):
            _print_opponents(result, console)
    if result.config.camera_frames:
        console.print(_camera_table(result))


#: The figures of the camera table, by camera.
_CAMERA_METRICS = (("ball_presence", "pres."), ("ball_location", "loc."), ("rate", "rate"))


def _camera_table(result: BenchmarkResult):
    """The paper's methods and the recommended ones on each line camera: the K213's large-test
    first, then each other camera's."""
    from rich import box
    from rich.table import Table

    cfg = result.config
    seed = cfg.large_seed
    cameras = [(K213, "large-test"), *((camera_by_name(n), camera_dataset(n)) for n in cfg.cameras)]
    table = Table(
        title="Other line cameras: Table 2's figures on large-test rendered with each (percent)",
        caption=(
            f"k213: large-test ({cfg.large_n:,} frames); the others: large-test's mix and seed"
            f" ({cfg.camera_frames:,} frames), every method fitted on paper-train seed"
            f" {cfg.seeds[0]} rendered with the same camera; {BEST_METHOD} (best) reads the"
            " other cameras resampled onto its K213 pitch"
        ),
        box=box.SIMPLE_HEAD,
    )
    table.add_column("method")
    for camera, _ in cameras:
        for _, heading in _CAMERA_METRICS:
            degrees = math.degrees(camera.fov)
            title = f"{camera.name}\n{camera.n_pixels} px {degrees:.0f}°\n{heading}"
            table.add_column(title, justify="right")
    for method in cfg.camera_methods:
        row = [f"{method} (best)" if method == BEST_METHOD else method]
        for _, dataset in cameras:
            for metric, _ in _CAMERA_METRICS:
                row.append(_value_cell(result, method, metric, dataset, seed))
        table.add_row(*row)
    return table


def _table_2(result: BenchmarkResult):
    """The paper's Table 2 with our figures beside its own; None when no paper method ran."""
    from rich import box
    from rich.table import Table

    cfg = result.config
    paper_methods = [m for m in (*PAPER_METHODS, *TABLE2_EXTRA) if m in cfg.methods]
    if not paper_methods:
        return None
    seeds = f"{min(cfg.seeds)}–{max(cfg.seeds)}" if len(cfg.seeds) > 1 else f"{cfg.seeds[0]}"
    large = (
        f"line 2: large-test ({cfg.large_n:,} frames, seed {cfg.large_seed}) "
        "with its 95 % Wilson interval; "
        if cfg.large_n
        else ""
    )
    table = Table(
        title=TABLE_2_TITLE,
        caption=(
            f"line 1: paper-test (100 frames), mean ± sd over seeds {seeds}; "
            + large
            + "last line: the paper's figure"
        ),
        box=box.SIMPLE_HEAD,
        show_lines=True,
    )
    table.add_column("")
    for method in paper_methods:
        table.add_column(METHOD_TITLES[method], justify="right")
    for metric in TABLE2_METRICS:
        table.add_row(METRIC_TITLES[metric], *(_cell(result, m, metric) for m in paper_methods))
    return table


def _every_metric_table(result: BenchmarkResult):
    """Every recogniser on every metric, on large-test (or paper-test, mean over seeds)."""
    from rich import box
    from rich.table import Table

    cfg = result.config
    dataset = "large-test" if cfg.large_n else "paper-test"
    seed = cfg.large_seed if cfg.large_n else None
    table = Table(
        title=f"Every recogniser on {dataset} (percent"
        + (", mean over seeds)" if seed is None else ")"),
        caption="This table and the two below print the figures alone; --json FILE writes each "
        "with its 95 % Wilson interval and its n.",
        box=box.SIMPLE_HEAD,
    )
    table.add_column("method")
    for metric in _SECOND_TABLE:
        table.add_column(SHORT_TITLES.get(metric, metric), justify="right")
    for method in cfg.methods:
        row = [method]
        for metric in _SECOND_TABLE:
            row.append(_value_cell(result, method, metric, dataset, seed))
        table.add_row(*row)
    return table


def _by_scene_table(result: BenchmarkResult):
    """Ball location by scene group on large-test; None without a large-test."""
    from rich import box
    from rich.table import Table

    cfg = result.config
    if not cfg.large_n:
        return None
    seed = cfg.large_seed
    groups = [
        g for g in GROUPS if result.find(cfg.methods[0], "ball_location", f"large-test:{g}", seed)
    ]
    table = Table(
        title="Where the methods fail: ball location correct (percent) on large-test, by scene",
        caption="near/middle/far: ball in view at that distance; border: ball cut by the "
        "image border; goal-mouth: ball before the goal; no-ball: ball out of view; "
        "wall-only: only walls in view; corner: only walls, a 45° corner among them; "
        "turning: motion blur. n = frames in the group.",
        box=box.SIMPLE_HEAD,
    )
    table.add_column("method")
    for group in groups:
        n = result.find(cfg.methods[0], "ball_location", f"large-test:{group}", seed).n
        table.add_column(f"{group}\nn={n}", justify="right")
    for method in cfg.methods:
        row = [method]
        for group in groups:
            row.append(_value_cell(result, method, "ball_location", f"large-test:{group}", seed))
        table.add_row(*row)
    return table


def _print_true_extents(result: BenchmarkResult, console) -> None:
    seed = result.config.large_seed
    error = result.find(TRUE_EXTENTS, "ball_distance_error", "large-test", seed)
    if error is None:
        return
    given = result.find(TRUE_EXTENTS, "ball_distance_given", "large-test", seed)
    cls = result.find(TRUE_EXTENTS, "distance_class", "large-test", seed)
    console.print(
        f"The ball's distance read from the true extents of large-test: median error"
        f" {_fmt(error.value, 2)} cm [{_fmt(error.low, 2)}–{_fmt(error.high, 2)}] over"
        f" {error.n:,} whole balls nearer than 0.40 m ({_fmt(given.value)} % given a distance);"
        f" distance class {_fmt(cls.value)} % right over the {cls.n:,} balls given one (a ball"
        " cut by the border gets a class only when its distance bound says near). dist. err cm:"
        " median |error| over the whole balls < 0.40 m a method gives a distance for; dist."
        " given: how many of them it gives one for.\n"
    )


#: Columns of the opponent table: (metric, dataset, title).
_OPPONENT_COLUMNS = (
    ("ball_presence", "opponent-test", "ball pres."),
    ("ball_location", "opponent-test", "ball loc."),
    ("ball_location_loss", "opponent-test", "ball loc.\nlost"),
    ("ball_location", "opponent-test:robot", "ball loc.\nrobot seen"),
    ("pixel_accuracy", "opponent-test", "pixel acc."),
    ("robot_presence", "opponent-test", "robot pres."),
    ("precision_robot", "opponent-test", "robot\nprecision"),
    ("recall_robot", "opponent-test", "robot\nrecall"),
    ("f1_robot", "opponent-test", "F1 robot"),
)


def _column_table(
    result: BenchmarkResult, columns: tuple[tuple[str, str, str], ...], title: str, caption: str
):
    """A table of every method (rows) by ``columns`` ((metric, dataset, title) each)."""
    from rich import box
    from rich.table import Table

    seed = result.config.large_seed
    table = Table(title=title, caption=caption, box=box.SIMPLE_HEAD)
    table.add_column("method")
    for _, _, heading in columns:
        table.add_column(heading, justify="right")
    for method in result.config.methods:
        row = [method]
        for metric, dataset, _ in columns:
            row.append(_value_cell(result, method, metric, dataset, seed))
        table.add_row(*row)
    return table


def _print_opponents(result: BenchmarkResult, console) -> None:
    cfg = result.config
    title = (
        f"With an opponent: opponent-test ({cfg.large_n:,} frames, seed {cfg.large_seed}; "
        "large-test's scenes with an opponent robot ahead in half of them) (percent)"
    )
    caption = (
        "ball loc. lost: large-test minus opponent-test over the same scenes, in points; "
        "robot seen: the frames with some robot pixel in view. A method that never labels "
        "ROBOT has robot recall 0 and no precision (–)."
    )
    console.print(_column_table(result, _OPPONENT_COLUMNS, title, caption))


_FAILURE_COLUMNS = (
    ("ball_missed", "large-test", "missed\nall"),
    ("ball_missed", "large-test:turning", "missed\nturning"),
    ("ball_missed", "large-test:stationary", "missed\nstationary"),
    ("ball_missed", "large-test:border", "missed\nborder"),
    ("ball_missed", "large-test:far", "missed\nfar"),
    ("ball_false", "large-test", "false\nno-ball"),
    ("ball_false", "large-test:wall-only", "false\nwall-only"),
    ("ball_false", "large-test:corner", "false\ncorner"),
    ("ball_as_goal", "large-test:far", "far px\nas goal"),
    ("ball_as_wall", "large-test:near", "near px\nas wall"),
)


def _print_failures(result: BenchmarkResult, console) -> None:
    caption = (
        "missed: frames with the ball in view where the method says no ball; false: "
        "frames without the ball where it reports one (wall-only: only walls in view; corner: "
        "only walls, a 45° corner among them); far px as goal / near px as wall: true ball "
        "pixels of far / near balls given that label."
    )
    title = "How the methods fail on large-test (percent)"
    console.print(_column_table(result, _FAILURE_COLUMNS, title, caption))


def write_records(records: Iterable[Record], path: str | Path) -> None:
    """Write records as a JSON list of objects, one-space indent (written whole, or not at all).

    Parameters
    ----------
    records : iterable of Record
        Each written as :meth:`Record.to_dict` gives it, in order.
    path : str or pathlib.Path
        The JSON file.
    """
    text = json.dumps([r.to_dict() for r in records], indent=1)
    with atomic_write(path, "w") as handle:
        handle.write(text + "\n")


def print_rows(rows: list[list[str]], title: str, stream: TextIO | None = None) -> None:
    """Print a table's rows (the first is the header) with rich: the first column left, the
    others right-aligned.

    Parameters
    ----------
    rows : list of list of str
    title : str
    stream : file, optional
        Default: standard output.
    """
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    for i, name in enumerate(rows[0]):
        table.add_column(name, justify="left" if i == 0 else "right")
    for row in rows[1:]:
        table.add_row(*row)
    Console(file=stream, highlight=False, width=200).print(table)


def write_json(result: HasRecords, path: str | Path) -> None:
    """Write every record of a study's result as JSON (:func:`write_records` of its ``records``).

    Parameters
    ----------
    result : BenchmarkResult, RobustnessResult, SequenceBenchmarkResult, MatchStudy, ...
        Anything with a ``records`` list of :class:`~linescan.evaluation.benchmark.Record`.
    path : str or pathlib.Path
        The JSON file.
    """
    write_records(result.records, path)


def _loss_cell(result: RobustnessResult, method: str, metric: str, world: str) -> str:
    rec = result.find(method, metric, world)
    if rec is None:
        return "–"
    loss = result.find(method, f"{metric}_loss", world)
    if loss is None:
        return _fmt(rec.value)
    half = (loss.high - loss.low) / 2.0  # the paired interval is symmetric
    return f"{_fmt(rec.value)}\n{-loss.value:+.1f} ± {half:.1f}"


def print_robustness(result: RobustnessResult, stream: TextIO | None = None) -> None:
    """Print each method's figures in every world, with the change against the standard one.

    Parameters
    ----------
    result : RobustnessResult
        What :func:`~linescan.evaluation.robustness.run_robustness` returned.
    stream : file-like, optional
        Where to print (default standard output).
    """
    from rich import box
    from rich.table import Table

    stream = stream or sys.stdout
    console = _console(stream)
    cfg = result.config
    worlds = Table(
        title="The worlds (each test set: large-test's mix, "
        f"{cfg.n_frames:,} frames, seed {cfg.seed}, the same scenes in every world)",
        box=box.SIMPLE_HEAD,
    )
    worlds.add_column("world")
    worlds.add_column("what differs from the world the methods were fitted on")
    for change in cfg.changes:
        worlds.add_row(change.name, change.what)
    console.print(worlds)
    for metric in ROBUSTNESS_METRICS:
        table = Table(
            title=f"{ROBUSTNESS_TITLES[metric]} (percent) when "
            f"the world changes; methods fitted on paper-train seed {cfg.train_seed}",
            caption="line 1: the figure in that world; line 2: its change against the standard "
            "world in points ± the half-width of the 95 % interval of the paired difference "
            "(the same scenes in every world).",
            box=box.SIMPLE_HEAD,
            show_lines=True,
        )
        table.add_column("method")
        for change in cfg.changes:
            table.add_column(change.name, justify="right")
        for method in cfg.methods:
            table.add_row(
                method, *(_loss_cell(result, method, metric, c.name) for c in cfg.changes)
            )
        console.print(table)
