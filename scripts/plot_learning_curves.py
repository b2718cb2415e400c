#!/usr/bin/python3
"""Plots the learning curves of training runs side by side (sert train's learning_curve.csv).

Usage: scripts/plot_learning_curves.py --out FILE.png LABEL=RUN_DIR ...  [--window 100]
Writes FILE.png and FILE.svg: the success rate and the coverage time over a moving window
of episodes, and the mean primary TD loss per episode, one line per run.
"""
import argparse
import math
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_curve(run_dir):
    path = os.path.join(run_dir, "learning_curve.csv")
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"plot_learning_curves: error: cannot read {path}: {e}")
    if not rows:
        sys.exit(f"plot_learning_curves: error: {path} has no episodes")
    return rows


def moving(values, window):
    """Mean over the last `window` values, skipping NaN (an episode without a training step
    has no loss); NaN where the window holds none."""
    out, queue = [], []
    for v in values:
        queue.append(v)
        if len(queue) > window:
            queue.pop(0)
        finite = [x for x in queue if not math.isnan(x)]
        out.append(sum(finite) / len(finite) if finite else float("nan"))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="output .png (an .svg is written beside it)")
    ap.add_argument("--window", type=int, default=100, help="moving-average window (episodes)")
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    args = ap.parse_args()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for pair in args.runs:
        if "=" not in pair:
            sys.exit(f"plot_learning_curves: error: '{pair}' is not LABEL=RUN_DIR")
        label, run_dir = pair.split("=", 1)
        rows = read_curve(run_dir)
        ep = [int(r["episode"]) + 1 for r in rows]
        success = [float(r["success"]) for r in rows]
        cover = [float(r["coverage_time_s"]) for r in rows]
        loss = [float(r["primary_loss"]) if r["primary_loss"] else float("nan") for r in rows]
        axes[0].plot(ep, [100 * v for v in moving(success, args.window)], label=label)
        axes[1].plot(ep, moving(cover, args.window), label=label)
        axes[2].plot(ep, moving(loss, args.window), label=label)
    axes[0].set_ylabel(f"training success rate (%, {args.window}-episode mean)")
    axes[1].set_ylabel(f"coverage time (s, {args.window}-episode mean)")
    axes[2].set_ylabel("primary TD loss (episode mean)")
    axes[2].set_yscale("log")
    for ax in axes:
        ax.set_xlabel("training episode")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    root, _ = os.path.splitext(args.out)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    for ext in (".png", ".svg"):
        tmp = root + ".tmp" + ext
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, root + ext)
    print(f"wrote {root}.png and {root}.svg")


if __name__ == "__main__":
    main()
