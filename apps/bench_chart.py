#!/usr/bin/env python3
"""One benchmark family's chart for `stepmap bench report`: grouped bars, a group per (variant,
size), a bar per run in its own colour, on a log axis of throughput, with a legend.

Usage: bench_chart.py SERIES.json OUT.png

SERIES.json is what apps/bench_report.h's chart_series writes: {"title", "xlabel", "ylabel",
"groups": [label per group], "runs": [{"label", "values": [throughput per group or null]}]}.
Draws off-screen (matplotlib's Agg backend) and needs no network. Exit status: 0 drawn; 2 bad
arguments or series; 3 matplotlib missing (the Debian package python3-matplotlib).
"""
import json
import math
import sys


def positive(value):
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


def draw(series, out_path, plt, Patch):
    groups = series["groups"]
    runs = series["runs"]
    n_groups, n_runs = len(groups), max(1, len(runs))
    width = 0.8 / n_runs
    fig, ax = plt.subplots(figsize=(max(6.4, 1.0 + 0.22 * n_groups * n_runs + 0.4 * n_groups), 4.8),
                           dpi=100)
    colours = plt.get_cmap("tab10")
    # The legend names every run in its colour (the same in every family's chart), also a run
    # without a bar in this family.
    legend = []
    for i, run in enumerate(runs):
        legend.append(Patch(facecolor=colours(i % 10), edgecolor="black", linewidth=0.4,
                            label=run["label"]))
        xs, ys = [], []
        for g, value in enumerate(run["values"][:n_groups]):
            if positive(value):
                xs.append(g - 0.4 + width * (i + 0.5))
                ys.append(value)
        if xs:
            ax.bar(xs, ys, width=width, color=colours(i % 10), edgecolor="black", linewidth=0.4)
    if any(positive(v) for run in runs for v in run["values"]):
        ax.set_yscale("log")
    ax.set_xticks(range(n_groups))
    rotate = n_groups > 6
    ax.set_xticklabels(groups, fontsize=8, rotation=30 if rotate else 0,
                       ha="right" if rotate else "center")
    ax.set_xlim(-0.6, n_groups - 0.4)
    ax.set_xlabel(series["xlabel"])
    ax.set_ylabel(series["ylabel"])
    ax.set_title(series["title"])
    ax.grid(axis="y", which="both", alpha=0.3)
    ax.set_axisbelow(True)
    ax.legend(handles=legend, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              title="run")
    fig.savefig(out_path, format="png", bbox_inches="tight")
    plt.close(fig)


def main(argv):
    if len(argv) != 3:
        print("usage: bench_chart.py SERIES.json OUT.png", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Patch
    except ImportError as e:
        print(f"bench_chart.py: matplotlib is missing (the Debian package python3-matplotlib): {e}",
              file=sys.stderr)
        return 3
    try:
        with open(argv[1], encoding="utf-8") as f:
            series = json.load(f)
        series["groups"], series["runs"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"bench_chart.py: {argv[1]}: not a chart series: {e}", file=sys.stderr)
        return 2
    draw(series, argv[2], plt, Patch)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
