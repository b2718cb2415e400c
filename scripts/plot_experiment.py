#!/usr/bin/python3
"""Plots of SERT's paper experiments (DESIGN.md §6) and path pictures (paper Fig. 5, 6, 15-17).

  plot_experiment.py --experiment DIR        every plot of DIR/experiment.json, as PNG and SVG
  plot_experiment.py --paths FILE.json --out PICTURE.png|.svg   one episode's paths

Run with Debian's Python (/usr/bin/python3, python3-matplotlib). Reads what `sert experiment
run` writes: experiment.json (the plots: file, kind, panel, metric, title), summary.json (mean,
std and 95 % CI over seeds), learning_curves.csv, coverage_curves.csv and paths/*.json.
Kinds: metric_vs_x (one line per algorithm with a shaded 95 % CI, the lower bound dashed),
learning_curve, coverage_curve, paths, bar.
"""
import argparse
import csv
import json
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

# t_{0.975, dof} for the CI of curves across seeds (as stats.cc).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]

LABELS = {
    "coverage_time_s": ("task completion time", "s"),
    "mission_time_s": ("mission time (with return to edge)", "s"),
    "joint_return": ("average reward (evaluation return)", "reward"),
    "overlap_cells": ("overlapped cells", "cells"),
    "overlap_area_m2": ("overlap area", "m²"),
    "covered_fraction": ("covered fraction", "fraction"),
    "coverage_at_100s": ("coverage rate after 100 s", "fraction"),
    "success": ("success rate", "fraction"),
    "uavs_failed": ("failed UAVs", "UAVs"),
    "collisions_obstacle": ("obstacle collisions", "count"),
    "collisions_uav": ("UAV collisions", "count"),
    "lb_gap": ("gap to the lower bound", "ratio"),
}
STYLE = {
    "sert-dqn": "tab:blue", "sert-dqn+": "tab:green", "sert-dqn-shared": "tab:purple",
    "sert-dqn-independent": "tab:brown", "madqn": "tab:red", "qmix": "tab:orange",
    "vdn": "tab:pink", "greedy": "tab:gray", "rollout": "tab:olive", "lower-bound": "black",
    "sert-dqn-guard": "tab:cyan", "sert-dqn+guard": "darkgreen",
}
UAV_COLOURS = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown",
               "tab:pink", "tab:olive"]


def ylabel(metric):
    name, unit = LABELS.get(metric, (metric.replace("_", " "), ""))
    return f"{name} ({unit})" if unit else name


def save(fig, out_dir, stem):
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out_dir, f"{stem}.{ext}"), dpi=150)
    plt.close(fig)


def mean_ci(values):
    n = len(values)
    if n == 0:
        return float("nan"), 0.0
    m = sum(values) / n
    if n < 2:
        return m, 0.0
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    t = T975[n - 2] if n - 1 <= 30 else 1.96
    return m, t * sd / math.sqrt(n)


def axis_of(exp, panel):
    for a in exp["axes"]:
        if a["panel"] == panel:
            return a
    return {"name": "condition", "unit": ""}


def plot_metric_vs_x(exp, summary, plot, out_dir):
    axis = axis_of(exp, plot["panel"])
    metric = plot["metric"]
    fig, ax = plt.subplots(figsize=(6, 4))
    algos = exp["algorithms"] + (["lower-bound"] if metric == "coverage_time_s" else [])
    drew = False
    for algo in algos:
        cells = [c for c in summary["cells"] if c["algo"] == algo and c["panel"] == plot["panel"]
                 and metric in c["metrics"]]
        if not cells:
            continue
        cells.sort(key=lambda c: c["x"])
        xs = [c["x"] for c in cells]
        ms = [c["metrics"][metric]["mean"] for c in cells]
        cis = [c["metrics"][metric]["ci95"] for c in cells]
        ls = "--" if algo in ("greedy", "rollout", "lower-bound") else "-"
        ax.plot(xs, ms, ls, marker="o", color=STYLE.get(algo), label=algo)
        ax.fill_between(xs, [m - c for m, c in zip(ms, cis)], [m + c for m, c in zip(ms, cis)],
                        color=STYLE.get(algo), alpha=0.2, linewidth=0)
        drew = True
    xs_all = [c["x"] for c in summary["cells"] if c["panel"] == plot["panel"]]
    if xs_all and all(float(x).is_integer() for x in xs_all):
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    unit = f" ({axis['unit']})" if axis["unit"] else ""
    ax.set_xlabel(axis["name"] + unit)
    ax.set_ylabel(ylabel(metric))
    ax.set_title(f"{exp['name']}: {plot['title']}")
    ax.grid(alpha=0.3)
    if drew:
        ax.legend(fontsize=8)
    save(fig, out_dir, plot["file"])


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def plot_learning_curve(exp, plot, out_dir):
    rows = read_csv(os.path.join(out_dir, "learning_curves.csv"))
    labels = {c["key"]: c["label"] for c in exp["conditions"]}
    # (condition, algo) -> seed -> [returns]
    runs = defaultdict(lambda: defaultdict(list))
    for r in rows:
        if r["return"] == "":
            continue
        runs[(r["condition"], r["algo"])][r["seed"]].append(float(r["return"]))
    fig, ax = plt.subplots(figsize=(7, 4))
    many = len({k[0] for k in runs}) > 1
    cmap = plt.get_cmap("viridis")
    for i, ((cond, algo), seeds) in enumerate(sorted(runs.items())):
        n = min(len(v) for v in seeds.values())
        window = max(1, n // 20)
        smoothed = []
        for v in seeds.values():
            v = v[:n]
            smoothed.append([sum(v[max(0, k - window + 1):k + 1]) / len(v[max(0, k - window + 1):k + 1])
                             for k in range(n)])
        stats = [mean_ci([s[k] for s in smoothed]) for k in range(n)]
        xs = list(range(1, n + 1))
        ms = [s[0] for s in stats]
        cis = [s[1] for s in stats]
        colour = cmap(i / max(1, len(runs) - 1)) if many else STYLE.get(algo)
        label = f"{algo}, {labels.get(cond, cond)}" if many else algo
        ax.plot(xs, ms, color=colour, label=label)
        ax.fill_between(xs, [m - c for m, c in zip(ms, cis)], [m + c for m, c in zip(ms, cis)],
                        color=colour, alpha=0.15, linewidth=0)
    ax.set_xlabel("training episode")
    ax.set_ylabel("episode return (moving mean, reward)")
    ax.set_title(f"{exp['name']}: {plot['title']}")
    ax.grid(alpha=0.3)
    if runs:
        ax.legend(fontsize=7, ncol=2 if len(runs) > 6 else 1)
    save(fig, out_dir, plot["file"])


def plot_coverage_curve(exp, plot, out_dir):
    rows = read_csv(os.path.join(out_dir, "coverage_curves.csv"))
    keys = {c["key"] for c in exp["conditions"] if not plot["panel"] or c["panel"] == plot["panel"]}
    # algo -> seed -> [(t, fraction)]
    curves = defaultdict(lambda: defaultdict(list))
    for r in rows:
        if r["condition"] in keys:
            curves[r["algo"]][r["seed"]].append((float(r["time_s"]), float(r["covered_fraction"])))
    fig, ax = plt.subplots(figsize=(6, 4))
    for algo in exp["algorithms"]:
        if algo not in curves:
            continue
        seeds = list(curves[algo].values())
        n = max(len(s) for s in seeds)
        dt = seeds[0][1][0] - seeds[0][0][0] if len(seeds[0]) > 1 else 1.0
        xs = [k * dt for k in range(n)]
        stats = [mean_ci([s[min(k, len(s) - 1)][1] for s in seeds]) for k in range(n)]
        ms = [s[0] for s in stats]
        cis = [s[1] for s in stats]
        ls = "--" if algo in ("greedy", "rollout") else "-"
        ax.plot(xs, ms, ls, color=STYLE.get(algo), label=algo)
        ax.fill_between(xs, [m - c for m, c in zip(ms, cis)], [m + c for m, c in zip(ms, cis)],
                        color=STYLE.get(algo), alpha=0.2, linewidth=0)
    ax.set_xlabel("mission time (s)")
    ax.set_ylabel("covered fraction of the area")
    ax.set_ylim(0, 1.05)
    ax.set_title(f"{exp['name']}: {plot['title']}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, out_dir, plot["file"])


def plot_bar(exp, summary, plot, out_dir):
    metric = plot["metric"]
    conds = [c for c in exp["conditions"] if not plot["panel"] or c["panel"] == plot["panel"]]
    algos = [a for a in exp["algorithms"] + ["lower-bound"]
             if any(c["algo"] == a and metric in c["metrics"] for c in summary["cells"])]
    bars = len(algos) * len(conds)
    fig, ax = plt.subplots(figsize=(max(5, min(1.2 * bars, 4 + 0.3 * bars)), 4))
    width = 0.8 / max(1, len(algos))
    drawn = 0
    for i, algo in enumerate(algos):
        xs, ms, cis = [], [], []
        for j, cond in enumerate(conds):
            cell = next((c for c in summary["cells"] if c["algo"] == algo
                         and c["condition"] == cond["key"] and metric in c["metrics"]), None)
            if cell is None:
                continue
            xs.append(j + (i - (len(algos) - 1) / 2) * width)
            ms.append(cell["metrics"][metric]["mean"])
            cis.append(cell["metrics"][metric]["ci95"])
        if xs:
            ax.bar(xs, ms, width, yerr=cis, capsize=3, color=STYLE.get(algo), label=algo)
            drawn += len(xs)
    ax.set_xticks(range(len(conds)))
    ax.set_xticklabels([c["label"] for c in conds])
    ax.set_ylabel(ylabel(metric))
    ax.set_title(f"{exp['name']}: {plot['title']} (bars: 95 % CI)")
    ax.grid(alpha=0.3, axis="y")
    if drawn:
        ax.legend(fontsize=8)
    else:  # a panel none of whose conditions ran at this size (a quick run)
        ax.text(0.5, 0.5, "no runs in this panel", transform=ax.transAxes, ha="center")
    save(fig, out_dir, plot["file"])


def draw_paths(ax, p, title):
    rows, cols = p["rows"], p["cols"]
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)  # row 0 at the top, as in the map files
    ax.set_aspect("equal")
    ax.set_xticks([c - 0.5 for c in range(cols + 1)], minor=True)
    ax.set_yticks([r - 0.5 for r in range(rows + 1)], minor=True)
    ax.grid(which="minor", color="0.8", linewidth=0.6)
    ax.tick_params(which="minor", length=0)
    cell_m = p.get("cell_m", 0)
    ax.set_xlabel(f"column (cells of {cell_m:g} m)")
    ax.set_ylabel("row")
    for r, c in p["obstacles"]:
        ax.add_patch(plt.Rectangle((c - 0.5, r - 0.5), 1, 1, color="0.25"))
    ur, uc = p["ugv"]
    ax.plot(uc, ur, marker="^", color="black", markersize=9, linestyle="none", label="UGV")
    n = len(p["uavs"])
    for i, u in enumerate(p["uavs"]):
        colour = UAV_COLOURS[i % len(UAV_COLOURS)]
        off = (i - (n - 1) / 2) * 0.08  # paths side by side where they share cells
        cells = u["cells"]
        xs = [c + off for _, c in cells]
        ys = [r + off for r, _ in cells]
        for k in range(1, len(cells)):
            lost = not u["connected"][k - 1]  # the link when this move was decided
            ax.plot(xs[k - 1:k + 1], ys[k - 1:k + 1], "--" if lost else "-", color=colour,
                    linewidth=1.8, alpha=0.9)
        ax.plot(xs[0], ys[0], "o", color=colour, markersize=9, markeredgecolor="black",
                label=f"UAV {i + 1} start")
        if u["failed_step"] >= 0:
            ax.plot(xs[-1], ys[-1], "X", color=colour, markersize=13, markeredgecolor="black",
                    label=f"UAV {i + 1} fails (step {u['failed_step']})")
        else:
            ax.plot(xs[-1], ys[-1], "s", color=colour, markersize=8, markeredgecolor="black",
                    label=f"UAV {i + 1} end")
    m = p.get("metrics", {})
    if m:
        title += f"\ncoverage time {m.get('coverage_time_s', 0):.0f} s, " \
                 f"{int(m.get('overlap_cells', 0))} overlapped cells" \
                 + ("" if m.get("success", 1) else ", not fully covered")
    ax.set_title(title, fontsize=9)
    ax.plot([], [], "--", color="0.3", label="comm loss")
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))


def plot_paths(exp, plot, out_dir):
    pdir = os.path.join(out_dir, "paths")
    files = sorted(f for f in os.listdir(pdir) if f.endswith(".json")) if os.path.isdir(pdir) else []
    order = {c["key"]: i for i, c in enumerate(exp["conditions"])}
    algos = {a: i for i, a in enumerate(exp["algorithms"])}
    paths = [json.load(open(os.path.join(pdir, f))) for f in files]
    paths.sort(key=lambda p: (order.get(p["condition"], 0), algos.get(p["algo"], 0)))
    if not paths:
        fig, ax = plt.subplots()
        ax.text(0.5, 0.5, "no paths recorded", ha="center")
        save(fig, out_dir, plot["file"])
        return
    cols = min(3, len(paths))
    rows = (len(paths) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    for ax, p in zip([a for row in axes for a in row], paths):
        draw_paths(ax, p, f"{p['algo']}, {p['label']}")
    for ax in [a for row in axes for a in row][len(paths):]:
        ax.axis("off")
    fig.suptitle(f"{exp['name']}: {plot['title']} (evaluation episode 0, seed 0)")
    save(fig, out_dir, plot["file"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", help="experiment output folder")
    ap.add_argument("--paths", help="one episode's path JSON (sert render)")
    ap.add_argument("--out", help="picture file for --paths (.png or .svg)")
    a = ap.parse_args()
    if a.paths:
        if not a.out:
            ap.error("--paths needs --out")
        p = json.load(open(a.paths))
        fig, ax = plt.subplots(figsize=(6.5, 4.8))
        draw_paths(ax, p, f"{p.get('algo', '')}, {p.get('label', '')}")
        fig.tight_layout()
        fig.savefig(a.out, dpi=150)
        return 0
    if not a.experiment:
        ap.error("give --experiment DIR or --paths FILE --out PICTURE")
    exp = json.load(open(os.path.join(a.experiment, "experiment.json")))
    summary = json.load(open(os.path.join(a.experiment, "summary.json")))
    for plot in exp["plots"]:
        kind = plot["kind"]
        if kind == "metric_vs_x":
            plot_metric_vs_x(exp, summary, plot, a.experiment)
        elif kind == "learning_curve":
            plot_learning_curve(exp, plot, a.experiment)
        elif kind == "coverage_curve":
            plot_coverage_curve(exp, plot, a.experiment)
        elif kind == "bar":
            plot_bar(exp, summary, plot, a.experiment)
        elif kind == "paths":
            plot_paths(exp, plot, a.experiment)
        else:
            print(f"unknown plot kind '{kind}' in experiment.json", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
