#!/usr/bin/env python3
"""Draws the figures of `nsr plot` from its two tidy tables (python3 + matplotlib, headless).

    python3 experiments/plot.py --curves FIG.csv --times FIG_time.csv --out FIG.png
                                [--time-out FIG_time.png] [--x cycles|epochs|env_steps]
                                [--stat mean|iqm]

--curves   task,method,x,value,low,high,n_seeds: one row per (task, method, x), the summary
           over seeds (value = mean or IQM, [low, high] = the band: mean -/+ std or the IQM's
           95 % bootstrap interval).
--times    task,method,time_s_mean,time_s_std[,n_seeds]: each method's final wall-clock time.
--out      the learning curves: one subplot per task (in the table's order, at most 4 per row),
           one line per method with its shaded band (clipped to the success-rate range [0, 1];
           the table keeps the unclipped numbers), x label per --x, y = success rate, a legend
           per subplot naming each method with its number of seeds.
--time-out the wall-clock bar chart, a second figure file (default <out stem>_time.<ext>): one
           group of bars per task, one bar per method (mean, error bar std), in seconds, minutes
           or hours by the largest mean.

The format follows each output's extension: png, pdf or svg. A method has the same colour in
every subplot and in both figures. The output is deterministic where matplotlib allows: the Agg
backend, a fixed SVG hash salt, and no dates or software versions in the file metadata.

Exit codes: 0 done, 2 bad arguments or a malformed table, 3 matplotlib is missing.
"""

import argparse
import csv
import math
import os
import sys

X_LABELS = {
    "cycles": "training cycles",
    "epochs": "epochs",
    "env_steps": "environment steps",
}
STAT_LABELS = {
    "mean": "success rate (mean \u00b1 std over seeds)",
    "iqm": "success rate (IQM, 95% bootstrap CI)",
}
FORMATS = ("png", "pdf", "svg")
CURVE_COLUMNS = ("task", "method", "x", "value", "low", "high", "n_seeds")
TIME_COLUMNS = ("task", "method", "time_s_mean", "time_s_std")


class TableError(Exception):
    """A malformed input table (message: 'FILE:LINE: what is wrong')."""


# ---------------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------------


def read_table(path, required):
    """The rows of the CSV at `path` as dicts; checks that the `required` columns exist."""
    try:
        with open(path, newline="", encoding="utf-8") as file:
            reader = csv.DictReader(file)
            missing = [name for name in required if name not in (reader.fieldnames or [])]
            if missing:
                raise TableError(f"{path}:1: missing column(s) {', '.join(missing)}")
            return [(reader.line_num, row) for row in reader]
    except OSError as error:
        raise TableError(f"{path}: cannot read ({error.strerror})") from None


def number(path, line, row, column):
    """The finite number in `column` of `row`."""
    text = row.get(column)
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise TableError(f"{path}:{line}: column '{column}': expected a number, got {text!r}")
    if not math.isfinite(value):
        raise TableError(f"{path}:{line}: column '{column}': expected a finite number")
    return value


def read_curves(path):
    """{task: {method: [(x, value, low, high, n_seeds), ...]}}, tasks in table order."""
    curves = {}
    for line, row in read_table(path, CURVE_COLUMNS):
        point = tuple(number(path, line, row, c) for c in CURVE_COLUMNS[2:])
        curves.setdefault(row["task"], {}).setdefault(row["method"], []).append(point)
    for methods in curves.values():
        for points in methods.values():
            points.sort()
    return curves


def read_times(path):
    """{task: {method: (mean_s, std_s)}}, tasks in table order."""
    times = {}
    for line, row in read_table(path, TIME_COLUMNS):
        mean = number(path, line, row, "time_s_mean")
        std = number(path, line, row, "time_s_std")
        times.setdefault(row["task"], {})[row["method"]] = (mean, std)
    return times


# ---------------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------------


def method_colors(*tables):
    """One colour per method name (sorted), the same in every subplot and figure."""
    from matplotlib import colormaps

    names = sorted({m for table in tables for methods in table.values() for m in methods})
    palette = colormaps["tab10"].colors
    return {name: palette[i % len(palette)] for i, name in enumerate(names)}


def grid(count, most_per_row=4):
    """(rows, columns) of a grid of `count` subplots."""
    columns = max(1, min(count, most_per_row))
    return (max(1, math.ceil(count / columns)), columns)


def save(figure, path):
    """Saves `figure` to `path` in the format of its extension, without dates in the metadata."""
    fmt = os.path.splitext(path)[1].lstrip(".").lower()
    metadata = {
        "png": {"Software": None},
        "pdf": {"Creator": None, "Producer": None, "CreationDate": None, "ModDate": None},
        "svg": {"Creator": None, "Date": None},
    }[fmt]
    figure.savefig(path, format=fmt, metadata=metadata, dpi=150)


def draw_curves(curves, colors, x_name, stat, path):
    """The learning-curve figure: one subplot per task, one line and band per method."""
    import matplotlib.pyplot as plt

    rows, columns = grid(len(curves))
    figure, axes = plt.subplots(
        rows, columns, figsize=(4.4 * columns, 3.4 * rows), squeeze=False, layout="constrained"
    )
    for index, (task, methods) in enumerate(curves.items()):
        ax = axes[index // columns][index % columns]
        for method in sorted(methods):
            points = methods[method]
            x = [p[0] for p in points]
            value = [p[1] for p in points]
            low = [min(1.0, max(0.0, p[2])) for p in points]
            high = [min(1.0, max(0.0, p[3])) for p in points]
            seeds = int(max(p[4] for p in points))
            color = colors[method]
            ax.fill_between(x, low, high, color=color, alpha=0.2, linewidth=0)
            marker = "o" if len(points) == 1 else None
            ax.plot(x, value, color=color, linewidth=1.6, marker=marker,
                    label=f"{method} ({seeds} seed{'s' if seeds != 1 else ''})")
        ax.set_title(task)
        ax.set_xlabel(X_LABELS[x_name])
        ax.set_ylim(-0.02, 1.02)
        ax.grid(True, alpha=0.3)
        if index % columns == 0:
            ax.set_ylabel(STAT_LABELS[stat])
        ax.legend(loc="best", fontsize="small")
    for index in range(len(curves), rows * columns):
        axes[index // columns][index % columns].set_visible(False)
    save(figure, path)
    plt.close(figure)


def time_unit(largest_s):
    """(divisor, label) for wall times whose largest is `largest_s` seconds."""
    if largest_s >= 2 * 3600:
        return 3600.0, "h"
    if largest_s >= 120:
        return 60.0, "min"
    return 1.0, "s"


def draw_times(times, colors, path):
    """The wall-clock bar chart: one group per task, one bar (mean, std error bar) per method."""
    import matplotlib.pyplot as plt

    methods = sorted({m for per_task in times.values() for m in per_task})
    tasks = list(times)
    figure, ax = plt.subplots(
        figsize=(max(4.4, 1.2 + 0.5 * len(methods) * max(1, len(tasks))), 3.4),
        layout="constrained",
    )
    if not tasks:
        ax.text(0.5, 0.5, "no timing data", ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()
    else:
        largest = max(mean for per_task in times.values() for mean, _ in per_task.values())
        divisor, unit = time_unit(largest)
        width = 0.8 / max(1, len(methods))
        for i, method in enumerate(methods):
            positions, heights, errors = [], [], []
            for t, task in enumerate(tasks):
                if method in times[task]:
                    mean, std = times[task][method]
                    positions.append(t - 0.4 + width * (i + 0.5))
                    heights.append(mean / divisor)
                    errors.append(std / divisor)
            ax.bar(positions, heights, width=width, yerr=errors, capsize=3,
                   color=colors[method], label=method)
        ax.set_xticks(range(len(tasks)), tasks)
        ax.set_ylabel(f"wall-clock time per run [{unit}]")
        ax.set_title("wall-clock time (mean \u00b1 std over seeds)")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    save(figure, path)
    plt.close(figure)


# ---------------------------------------------------------------------------------------------
# Entry point
# ---------------------------------------------------------------------------------------------


def parse_arguments(argv):
    """The checked command line."""
    parser = argparse.ArgumentParser(description="Draw nsr plot's figures from its tables.")
    parser.add_argument("--curves", required=True, help="tidy curve table (CSV)")
    parser.add_argument("--times", help="tidy wall-clock table (CSV); none: no time figure")
    parser.add_argument("--out", required=True, help="learning-curve figure (.png/.pdf/.svg)")
    parser.add_argument("--time-out", help="bar chart figure (default <out stem>_time.<ext>)")
    parser.add_argument("--x", choices=sorted(X_LABELS), default="cycles", help="x axis")
    parser.add_argument("--stat", choices=sorted(STAT_LABELS), default="mean", help="summary")
    args = parser.parse_args(argv)
    stem, extension = os.path.splitext(args.out)
    if extension.lstrip(".").lower() not in FORMATS:
        parser.error(f"--out: expected a .png, .pdf or .svg file, got {args.out!r}")
    if args.time_out is None:
        args.time_out = f"{stem}_time{extension}"
    elif os.path.splitext(args.time_out)[1].lstrip(".").lower() not in FORMATS:
        parser.error(f"--time-out: expected a .png, .pdf or .svg file, got {args.time_out!r}")
    return args


def main(argv=None):
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    try:
        import matplotlib
    except ImportError:
        print("plot.py: python3 with matplotlib is needed (apt-get install python3-matplotlib)",
              file=sys.stderr)
        return 3
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "nsr-bullet"
    try:
        curves = read_curves(args.curves)
        times = read_times(args.times) if args.times else {}
    except TableError as error:
        print(f"plot.py: {error}", file=sys.stderr)
        return 2
    if not curves:
        print(f"plot.py: {args.curves}: no rows", file=sys.stderr)
        return 2
    colors = method_colors(curves, times)
    draw_curves(curves, colors, args.x, args.stat, args.out)
    if args.times:
        draw_times(times, colors, args.time_out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
