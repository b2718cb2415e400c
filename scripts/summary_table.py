#!/usr/bin/python3
"""Prints summary.json files of `sert simulate` / `sert eval` side by side.

Usage: scripts/summary_table.py [--markdown] LABEL=DIR_OR_SUMMARY_JSON ...
Columns: success rate, mean coverage time (± sd), overlapped cells, gap to the lower bound;
the lower bound of the first summary closes the table (all rows share the evaluation seeds).
"""
import json
import os
import sys


def load(path):
    if os.path.isdir(path):
        path = os.path.join(path, "summary.json")
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"summary_table: error: cannot read {path}: {e}")


def main(argv):
    markdown = "--markdown" in argv
    pairs = [a for a in argv if a != "--markdown"]
    if not pairs or any("=" not in p for p in pairs):
        sys.exit(__doc__.strip())
    rows = []
    lb = None
    for pair in pairs:
        label, path = pair.split("=", 1)
        s = load(path)
        m = s["metrics"]
        if lb is None:
            lb = m["lb_s"]["mean"]
        rows.append([
            label,
            f'{100 * s["success_rate"]:.0f} %',
            f'{m["coverage_time_s"]["mean"]:.1f} ± {m["coverage_time_s"]["std"]:.1f}',
            f'{m["overlap_cells"]["mean"]:.2f}',
            f'{s["mean_lb_gap"]:.3f}',
        ])
    rows.append(["lower bound", "", f"{lb:.1f}", "", "0"])
    head = ["policy", "success", "coverage time (s)", "overlapped cells", "gap to LB"]
    if markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in rows:
            print("| " + " | ".join(r) + " |")
        return
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
    for r in [head] + rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))


if __name__ == "__main__":
    main(sys.argv[1:])
