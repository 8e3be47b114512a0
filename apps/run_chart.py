#!/usr/bin/env python3
"""Charts along a closed-loop run for `stepmap demo` and `stepmap run overhead`: one PNG per
series file, panels stacked over a shared x axis of stance changes.

Usage: run_chart.py SERIES.json OUT.png [SERIES.json OUT.png ...]

SERIES.json is what apps/run_charts.h's run_charts writes: {"title", "xlabel", "x": [x per
point], "xlim": [low, high], "events": [{"x", "label"}], "panels": [{"ylabel", "kind", "yscale",
"series": [{"label", "values": [value per x, or null]}], "hlines": [{"y", "label"}], "empty"}]}.
A panel's kind is "stacked" (bars stacked, a null counting 0), "lines" (lines with markers,
broken at nulls) or "points" (markers); its yscale is "linear", "log" or "symlog" (linear up to
10); "empty" is the text shown when it has no value. Events are dotted vertical lines.
Draws off-screen (matplotlib's Agg backend) and needs no network. Exit status: 0 every chart
drawn; 1 a chart failed (no file is left for it); 2 bad arguments or series; 3 matplotlib missing
(the Debian package python3-matplotlib).
"""
import json
import math
import os
import sys

# The series take tab10's colours in order; the experimenter's events are grey.
EVENT_COLOUR = "0.45"


def finite(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def as_float(value):
    return float(value) if finite(value) else math.nan


def event_label(events):
    if len(events) == 1:
        text = str(events[0]["label"])
        return "k = %g: %s" % (events[0]["x"], text if len(text) <= 60 else text[:57] + "...")
    return "experimenter's events (k = %s)" % ", ".join("%g" % e["x"] for e in events)


def draw_panel(ax, x, panel, colours):
    series = panel["series"]
    kind = panel.get("kind", "lines")
    drawn = False
    if kind == "stacked":
        bottom = [0.0] * len(x)
        for i, s in enumerate(series):
            heights = [v if finite(v) else 0.0 for v in s["values"][: len(x)]]
            heights += [0.0] * (len(x) - len(heights))
            if any(h != 0 for h in heights):
                ax.bar(x, heights, bottom=bottom, width=0.8, color=colours(i % 10),
                       label=s["label"], edgecolor="none")
                drawn = True
            bottom = [b + h for b, h in zip(bottom, heights)]
    else:
        style = {"lines": dict(marker="o", markersize=3, linewidth=1.2),
                 "points": dict(marker="o", markersize=5, linestyle="none")}[kind]
        for i, s in enumerate(series):
            ys = [as_float(v) for v in s["values"][: len(x)]]
            if any(not math.isnan(y) for y in ys):
                ax.plot(x[: len(ys)], ys, color=colours(i % 10), label=s["label"], **style)
                drawn = True
    for h in panel.get("hlines", []):
        ax.axhline(h["y"], color="tab:red", linewidth=1.2, linestyle="--", label=h.get("label"))
    scale = panel.get("yscale", "linear")
    if scale == "symlog":
        ax.set_yscale("symlog", linthresh=10)
        ax.set_ylim(bottom=0)
    elif scale == "log" and drawn:
        ax.set_yscale("log")
    if not drawn:
        ax.text(0.5, 0.5, panel.get("empty", "no data"), transform=ax.transAxes, ha="center",
                va="center", color="0.4")
    ax.set_ylabel(panel["ylabel"])
    ax.grid(axis="y", which="major", alpha=0.3)
    ax.set_axisbelow(True)


def draw(series, out_path, plt, MaxNLocator):
    x = [as_float(v) for v in series["x"]]
    panels = series["panels"]
    events = [e for e in series.get("events", []) if finite(e.get("x"))]
    fig, axes = plt.subplots(len(panels), 1, sharex=True, squeeze=False, dpi=100,
                             figsize=(10, 1.0 + 3.2 * len(panels)))
    colours = plt.get_cmap("tab10")
    for ax, panel in zip(axes[:, 0], panels):
        draw_panel(ax, x, panel, colours)
        for n, e in enumerate(events):
            ax.axvline(e["x"], color=EVENT_COLOUR, linestyle=":", linewidth=1.5,
                       label=event_label(events) if n == 0 else None)
        handles, labels = ax.get_legend_handles_labels()
        if handles:
            ax.legend(handles, labels, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1, 0].xaxis.set_major_locator(MaxNLocator(integer=True))
    low, high = series.get("xlim", [None, None])
    if finite(low) and finite(high) and high > low:
        axes[-1, 0].set_xlim(low, high)
    axes[-1, 0].set_xlabel(series["xlabel"])
    axes[0, 0].set_title(series["title"])
    fig.savefig(out_path, format="png", bbox_inches="tight")
    plt.close(fig)


def main(argv):
    if len(argv) < 3 or len(argv) % 2 != 1:
        print("usage: run_chart.py SERIES.json OUT.png [SERIES.json OUT.png ...]", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.ticker import MaxNLocator
    except ImportError as e:
        print(f"run_chart.py: matplotlib is missing (the Debian package python3-matplotlib): {e}",
              file=sys.stderr)
        return 3
    status = 0
    for series_path, out_path in zip(argv[1::2], argv[2::2]):
        try:
            with open(series_path, encoding="utf-8") as f:
                series = json.load(f)
            series["x"], series["panels"], series["title"], series["xlabel"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"run_chart.py: {series_path}: not a chart series: {e}", file=sys.stderr)
            status = max(status, 2)
            continue
        try:
            draw(series, out_path, plt, MaxNLocator)
        except Exception as e:  # said, and the next chart drawn all the same
            print(f"run_chart.py: {out_path}: {type(e).__name__}: {e}", file=sys.stderr)
            if os.path.exists(out_path):
                os.remove(out_path)
            status = max(status, 1)
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
