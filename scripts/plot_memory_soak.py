#!/usr/bin/env python3
"""Thins and plots the samples of scripts/memory_soak.sh (memory over a long run).

    python3 scripts/plot_memory_soak.py SOAK_DIR/memory.csv --fill-cycle 50 \
        --cycles-per-epoch 50 --out docs/memory_soak/memory_soak

writes OUT.csv (one sample per --every seconds, default 30, plus the last) and OUT.png and
OUT.svg: resident memory (VmRSS, and the peak VmHWM) against time, the cycle on a second axis,
a line where the replay buffers are full and a tick at every epoch's end (checkpoint and
evaluation).
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("samples", help="memory.csv of a soak")
    parser.add_argument("--fill-cycle", type=int, required=True, help="cycle at which the buffers are full")
    parser.add_argument("--cycles-per-epoch", type=int, default=50)
    parser.add_argument("--every", type=float, default=30.0, help="seconds between kept samples")
    parser.add_argument("--out", required=True, help="output stem (.csv, .png, .svg are added)")
    parser.add_argument("--title", default="nsr train, FetchPush NSR, paper protocol, buffer_size=2500")
    args = parser.parse_args()

    # Read every sample; keep one per --every seconds (and the last) for the committed table.
    with open(args.samples, newline="") as f:
        rows = list(csv.DictReader(f))
    kept, next_time = [], 0.0
    for i, row in enumerate(rows):
        if float(row["time_s"]) >= next_time or i == len(rows) - 1:
            kept.append(row)
            next_time = float(row["time_s"]) + args.every
    with open(args.out + ".csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(kept)

    # Plot from all samples: RSS and peak in MiB against minutes, cycles on the right axis.
    minutes = [float(r["time_s"]) / 60 for r in rows]
    rss = [float(r["rss_mib"]) for r in rows]
    hwm = [float(r["hwm_mib"]) for r in rows]
    cycles = [int(r["cycle"]) for r in rows]
    fig, (ax, zoom) = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True,
                                   gridspec_kw={"height_ratios": [3, 2]})
    ax.plot(minutes, rss, color="tab:blue", label="resident (VmRSS)")
    ax.plot(minutes, hwm, color="tab:blue", linestyle=":", label="peak (VmHWM)")
    ax.set_ylabel("MiB")
    top = max(hwm)
    ax.set_ylim(0, top * 1.15)
    right = ax.twinx()
    right.plot(minutes, cycles, color="tab:gray", linewidth=1, label="cycle")
    right.set_ylabel("cycles done")
    right.set_ylim(0, max(cycles) * 1.15 + 1)
    # Where the buffers are full, and each epoch's end (checkpoint, evaluation).
    fill = next((m for m, c in zip(minutes, cycles) if c >= args.fill_cycle), None)
    if fill is not None:
        ax.axvline(fill, color="tab:red", linestyle="--", linewidth=1, label="buffers full")
    epoch_ends = [m for k, (m, c) in enumerate(zip(minutes, cycles))
                  if k > 0 and c // args.cycles_per_epoch > cycles[k - 1] // args.cycles_per_epoch]
    for m in epoch_ends:
        ax.axvline(m, color="tab:green", linewidth=0.5, alpha=0.6)
    if epoch_ends:
        ax.plot([], [], color="tab:green", linewidth=0.5, label="epoch end (checkpoint)")
    lines = ax.get_legend_handles_labels()
    more = right.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="lower right", fontsize=8)
    ax.set_title(args.title, fontsize=9)
    # Lower panel: RSS from the fill on, relative to its value at the fill, on a fine scale.
    zoom.set_xlabel("minutes since start")
    if fill is not None:
        base = next(r for m, r in zip(minutes, rss) if m >= fill)
        after = [(m, r - base) for m, r in zip(minutes, rss) if m >= fill]
        zoom.plot([m for m, _ in after], [d for _, d in after], color="tab:blue")
        zoom.axhline(0, color="tab:gray", linewidth=0.5)
        zoom.axvline(fill, color="tab:red", linestyle="--", linewidth=1)
        for m in epoch_ends:
            zoom.axvline(m, color="tab:green", linewidth=0.5, alpha=0.6)
        spread = max(1.0, max(abs(d) for _, d in after) * 1.3)
        zoom.set_ylim(-spread, spread)
        zoom.set_ylabel(f"RSS - {base:.1f} MiB\n(its value at the fill)")
    fig.tight_layout()
    fig.savefig(args.out + ".png", dpi=110)
    fig.savefig(args.out + ".svg")


if __name__ == "__main__":
    main()
