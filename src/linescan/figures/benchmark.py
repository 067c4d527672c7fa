"""The benchmark as a PNG (``linescan benchmark --png``): Table 2's metrics as bars beside the
paper's figures, over a Figure-5-style plot of the edge filters on one paper-test frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from linescan.evaluation.benchmark import PAPER_TABLE2, TABLE2_METRICS, BenchmarkResult
from linescan.evaluation.report import METRIC_TITLES
from linescan.figures.scene import pyplot, save_png
from linescan.perception.edges import edge_responses

__all__ = ["plot_benchmark"]


def _example_frame(result: BenchmarkResult) -> int:
    """A frame of the example set showing wall, ball and goal (like Figure 5), else the first."""
    frames = result.example
    labels = frames.labels
    has_all = (labels == 0).any(1) & (labels == 1).any(1) & (labels == 2).any(1)
    wide = (labels == 1).sum(axis=1) >= 6
    candidates = np.flatnonzero(has_all & wide & (frames.turn_rate == 0))
    return int(candidates[0]) if candidates.size else 0


def plot_benchmark(result: BenchmarkResult, path: str | Path) -> None:
    """Draw the benchmark as a PNG.

    Top: grouped bars of the three Table-2 metrics per method (paper-test mean, error bars ±
    sd), the paper's figures marked. Bottom: a Figure-5-style plot of one paper-test frame: raw
    data dotted, the two filter responses solid, accepted edges marked, the true labels coloured.

    Parameters
    ----------
    result : BenchmarkResult
        What :func:`~linescan.evaluation.benchmark.run_benchmark` returned.
    path : str or pathlib.Path
        The PNG to write (whole, or not at all).
    """
    plt = pyplot()
    fig, (bars, edges) = plt.subplots(2, 1, figsize=(12, 9), gridspec_kw={"height_ratios": [3, 2]})
    try:
        _draw_bars(bars, result, plt.get_cmap("tab20"))
        _draw_edges(edges, result)
        fig.tight_layout()
        save_png(fig, path)
    finally:
        plt.close(fig)


def _draw_bars(bars, result: BenchmarkResult, colour_map) -> None:
    """Table 2's metrics on paper-test, a group of bars per metric and one bar per method."""
    cfg = result.config
    methods = list(cfg.methods)
    width = 0.8 / len(methods)
    x = np.arange(len(TABLE2_METRICS))
    colours = colour_map(np.linspace(0, 1, max(len(methods), 2)))
    for i, method in enumerate(methods):
        recs = [result.find(method, metric, "paper-test") for metric in TABLE2_METRICS]
        values = [np.nan if r is None else r.value for r in recs]
        errors = [0.0 if r is None or r.sd is None else r.sd for r in recs]
        pos = x - 0.4 + width * (i + 0.5)
        bars.bar(pos, values, width, yerr=errors, capsize=2, color=colours[i], label=method)
        paper = [PAPER_TABLE2[m].get(method, np.nan) for m in TABLE2_METRICS]
        bars.scatter(
            pos,
            paper,
            marker="D",
            s=36,
            color="black",
            zorder=3,
            label="paper (Table 2)" if i == 0 else None,
        )
    bars.set_xticks(x, [METRIC_TITLES[m] for m in TABLE2_METRICS])
    bars.set_ylabel("percent")
    bars.set_ylim(0, 122)  # room above the bars for the legend
    bars.set_title(f"paper-test, mean ± sd over {len(cfg.seeds)} seed(s); diamonds: the paper")
    bars.legend(ncol=5, fontsize=8, loc="upper center")


def _draw_edges(edges, result: BenchmarkResult) -> None:
    """Figure 5's plot of the example frame: raw data, filter responses, edges, labels."""
    frames = result.example
    index = _example_frame(result)
    raw = frames.scanlines[index] / 255.0
    resp = edge_responses(raw)
    resp0 = edge_responses(raw, edge_threshold=0.0)
    pixels = np.arange(raw.size)
    edges.plot(pixels, raw, ":", color="grey", label="raw data")
    edges.plot(pixels, resp.rising[0], "-", color="tab:red", label="rising mask [-1 -1 1 1]")
    edges.plot(pixels, resp.falling[0], "-", color="tab:blue", label="falling mask [1 1 -1 -1]")
    for mask, response, marker, colour in (
        (resp.rising_edges[0], resp.rising[0], "*", "tab:red"),
        (resp.falling_edges[0], resp.falling[0], "v", "tab:blue"),
    ):
        edges.scatter(pixels[mask], response[mask], marker=marker, s=90, color=colour, zorder=3)
    for dropped, response in (
        (resp0.rising_edges[0] & ~resp.rising_edges[0], resp.rising[0]),
        (resp0.falling_edges[0] & ~resp.falling_edges[0], resp.falling[0]),
    ):
        edges.scatter(pixels[dropped], response[dropped], marker="x", s=16, color="dimgrey")
    edges.scatter(
        [], [], marker="x", s=16, color="dimgrey", label="peaks dropped by the edge threshold"
    )
    label_colours = np.array(["lightgrey", "gold", "black", "tab:purple"])
    edges.scatter(
        pixels, raw, c=label_colours[frames.labels[index]], s=14, zorder=2, edgecolors="none"
    )
    edges.set_xlabel("pixel")
    edges.set_title(
        f"Figure 5 style: paper-test seed {result.config.seeds[0]}, frame {index} "
        "(dots coloured by true label: wall grey, ball gold, goal black)"
    )
    edges.legend(fontsize=8, loc="upper right")
