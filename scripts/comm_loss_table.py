#!/usr/bin/env python3
"""The table of scripts/comm-loss-study: per condition, SERT-DQN and SERT-DQN+ on the same
evaluation episodes, the same networks without faults, the prediction layer's accuracy, and the
paired differences with their 95 % intervals (normal approximation over episodes).

usage: scripts/comm_loss_table.py OUT_DIR
"""
import csv
import glob
import math
import os
import statistics as st
import sys


def load(d):
    with open(os.path.join(d, 'metrics.csv')) as f:
        return {int(r['episode']): r for r in csv.DictReader(f)}


def half_width(x):
    return 1.96 * st.stdev(x) / math.sqrt(len(x)) if len(x) > 1 else 0.0


def main():
    if len(sys.argv) != 2:
        sys.exit('usage: comm_loss_table.py OUT_DIR')
    out = sys.argv[1]
    conds = sorted({os.path.basename(p)[:-len('_sert-dqn+')]
                    for p in glob.glob(os.path.join(out, '*_sert-dqn+'))})
    if not conds:
        sys.exit(f'comm_loss_table.py: no *_sert-dqn+ folders in {out}')
    print('| condition (episodes) | no fault: time (s) | SERT-DQN: success, time (s), overlap '
          '| SERT-DQN+: success, time (s), overlap | UAV-steps out of contact '
          '| predicted / wrong (reverted) cells | SERT-DQN+ − SERT-DQN (s) | wins/ties/losses '
          '| SERT-DQN − no fault (s) |')
    print('|---|---|---|---|---|---|---|---|---|')
    for c in conds:
        nf = load(os.path.join(out, c.split('_')[0] + '_nofault'))
        d = load(os.path.join(out, c + '_sert-dqn'))
        p = load(os.path.join(out, c + '_sert-dqn+'))
        ks = sorted(d)
        if sorted(p) != ks or not set(ks) <= set(nf):
            sys.exit(f'comm_loss_table.py: {c}: the folders hold different episodes')

        def col(m, key):
            return [float(m[k][key]) for k in ks]

        def row(m):
            return (f"{100 * st.mean(col(m, 'success')):.0f} %, "
                    f"{st.mean(col(m, 'coverage_time_s')):.1f}, "
                    f"{st.mean(col(m, 'overlap_cells')):.2f}")

        diff = [a - b for a, b in zip(col(p, 'coverage_time_s'), col(d, 'coverage_time_s'))]
        loss = [a - b for a, b in zip(col(d, 'coverage_time_s'), col(nf, 'coverage_time_s'))]
        wins = sum(x < 0 for x in diff)
        ties = sum(x == 0 for x in diff)
        print(f"| {c} ({len(ks)}) | {st.mean(col(nf, 'coverage_time_s')):.1f} | {row(d)} | "
              f"{row(p)} | {st.mean(col(p, 'steps_disconnected')):.1f} | "
              f"{st.mean(col(p, 'predicted_cells')):.2f} / "
              f"{st.mean(col(p, 'wrong_predictions')):.2f} | "
              f"{st.mean(diff):+.1f} ± {half_width(diff):.1f} | "
              f"{wins}/{ties}/{len(diff) - wins - ties} | "
              f"{st.mean(loss):+.1f} ± {half_width(loss):.1f} |")


if __name__ == '__main__':
    main()
