#!/usr/bin/env python3
"""Paired comparison of evaluation folders against a reference on the same episodes.

usage: scripts/paired_table.py REFERENCE_DIR RUN_DIR...

Each folder holds a metrics.csv (or eval_metrics.csv) of `sert eval` / `sert simulate` made with the same
--episodes and --seed (so episode k is the same episode in every folder). Prints, per run:
success, mean coverage time, overlap, and the paired difference to the reference (mean over
episodes, wins/ties/losses in coverage time); then the mean over runs (training seeds) with
its 95 % Student-t interval. The loading and the interval are ablation_table.py's.
"""
import os
import statistics as st
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ablation_table import interval, load  # noqa: E402


def main():
    if len(sys.argv) < 3:
        sys.exit('usage: scripts/paired_table.py REFERENCE_DIR RUN_DIR...')
    ref = load(sys.argv[1])
    keys = sorted(ref)
    per = []
    for d in sys.argv[2:]:
        m = load(d)
        if sorted(m) != keys:
            sys.exit(f'paired_table.py: {d}: not the episodes of {sys.argv[1]}')
        ct = [float(m[k]['coverage_time_s']) for k in keys]
        ov = [float(m[k]['overlap_cells']) for k in keys]
        su = [float(m[k]['success']) for k in keys]
        diff = [float(m[k]['coverage_time_s']) - float(ref[k]['coverage_time_s']) for k in keys]
        w = sum(1 for x in diff if x < 0)
        t = sum(1 for x in diff if x == 0)
        lo = sum(1 for x in diff if x > 0)
        per.append((st.mean(su), st.mean(ct), st.mean(ov), st.mean(diff)))
        print(f'{d}: success {100 * st.mean(su):.0f} %, time {st.mean(ct):.1f}, overlap '
              f'{st.mean(ov):.2f}, vs reference {st.mean(diff):+.1f} s (W/T/L {w}/{t}/{lo})')
    n = len(per)
    for i, name in [(1, 'time'), (2, 'overlap'), (3, 'diff vs reference')]:
        xs = [p[i] for p in per]
        ci = interval(xs) if n > 1 else 0
        print(f'{name}: {st.mean(xs):.2f} ± {ci:.2f} (95 % over {n} seeds)')
    print(f"reference {st.mean(float(ref[k]['coverage_time_s']) for k in keys):.1f}")


if __name__ == '__main__':
    main()
