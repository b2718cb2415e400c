#!/usr/bin/env python3
"""A markdown ablation table: rows of training seeds evaluated on the same episodes.

usage: scripts/ablation_table.py --greedy DIR [--ref LABEL] LABEL=DIR,DIR,... ...

Each LABEL names a row; its DIRs are one evaluation folder per training seed (a metrics.csv
of `sert eval`, or eval_metrics.csv as in docs/results), all made with the same --episodes
and --seed as the greedy planner's folder DIR, so that episode k is the same episode in every
folder. A folder's run.json (the training run's, copied beside the evaluation) is looked for
in the folder itself, for NAME-guard in NAME, and for P/heldout/NAME in P/NAME.

Per row: the seeds, missions finished, episodes at the endurance bound (truncated; for
folders NAME-guard of `sert eval --loop-guard`, also those of NAME, the same policy without
the guard, where that folder exists), the mean
coverage time, the overlapped cells, the paired difference to greedy and, with --ref, to the
reference row (the k-th folder of a row against the k-th of the reference: list the seeds in
the same order; a row of one folder, a planner, against each of the reference's), and the training wall time, per run and per environment step (demonstrations
and pre-training included); each mean over seeds with its 95 % Student-t interval.
"""
import argparse
import csv
import json
import math
import os
import statistics as st
import sys

T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}


def load(folder):
    path = os.path.join(folder, 'metrics.csv')
    if not os.path.exists(path):
        path = os.path.join(folder, 'eval_metrics.csv')
    if not os.path.exists(path):
        sys.exit(f'ablation_table.py: {folder}: no metrics.csv or eval_metrics.csv')
    with open(path) as f:
        return {int(r['episode']): r for r in csv.DictReader(f)}


def run_json(folder):
    name = folder[:-len('-guard')] if folder.endswith('-guard') else folder
    up = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(name))),
                      os.path.basename(name))  # heldout/NAME: the run is ../NAME
    for d in (folder, name, up):
        if os.path.exists(os.path.join(d, 'run.json')):
            with open(os.path.join(d, 'run.json')) as f:
                return json.load(f)
    return None


def interval(xs):
    if len(xs) < 2:
        return float('nan')
    return T95[len(xs) - 1] * st.stdev(xs) / math.sqrt(len(xs))


def fmt(xs, digits=1):
    m = st.mean(xs)
    text = f'{m:.{digits}f}' if len(xs) < 2 else f'{m:.{digits}f} ± {interval(xs):.{digits}f}'
    return text.replace('-', '−')


def times(episodes, keys):
    return [float(episodes[k]['coverage_time_s']) for k in keys]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--greedy', required=True, help="the greedy planner's evaluation folder")
    ap.add_argument('--ref', help='the row the others are paired with, seed by seed')
    ap.add_argument('rows', nargs='+', metavar='LABEL=DIR,DIR,...')
    args = ap.parse_args()

    greedy = load(args.greedy)
    keys = sorted(greedy)
    rows = []
    for spec in args.rows:
        label, sep, dirs = spec.rpartition('=')  # a label may hold '='; folders may not
        if not sep or not dirs:
            sys.exit(f'ablation_table.py: row "{spec}": expected LABEL=DIR,DIR,...')
        evals = [load(d) for d in dirs.split(',')]
        for d, e in zip(dirs.split(','), evals):
            if sorted(e) != keys:
                sys.exit(f'ablation_table.py: {d}: not the episodes of {args.greedy}')
        rows.append((label, dirs.split(','), evals))
    ref = None
    if args.ref:
        found = [r for r in rows if r[0] == args.ref]
        if not found:
            sys.exit(f'ablation_table.py: --ref "{args.ref}" is not one of the rows')
        ref = found[0]

    def total(evals, column):
        return sum(int(float(e[k][column])) for e in evals for k in keys)

    def overlap(e):
        return st.mean(float(e[k]['overlap_cells']) for k in keys)

    gt = times(greedy, keys)
    ref_times = [times(r, keys) for r in ref[2]] if ref else []
    print('| variant | seeds | missions finished | at the endurance bound | coverage time (s) '
          '| overlapped cells | − greedy, paired (s) |' + (' − reference, paired (s) |' if ref else '')
          + ' training wall per run (s) | per env step (ms) |')
    print('|---|---|---|---|---|---|---|' + ('---|' if ref else '') + '---|---|')
    for label, dirs, evals in rows:
        row_times = [times(e, keys) for e in evals]
        runs = [run_json(d) for d in dirs]
        bound = str(total(evals, 'truncated'))
        plain = [d[:-len('-guard')] for d in dirs if d.endswith('-guard')]
        if len(plain) == len(dirs) and all(os.path.isdir(d) for d in plain):
            bound += f' ({total([load(d) for d in plain], "truncated")} without the guard)'
        vs_greedy = [st.mean(a - b for a, b in zip(t, gt)) for t in row_times]
        # without a run.json, one folder is a planner's: no seeds
        seeds = str(len(evals)) if any(runs) or len(evals) > 1 else ''
        cells = [label, seeds, f'{total(evals, "success")} / {len(evals) * len(keys)}', bound,
                 fmt([st.mean(t) for t in row_times]), fmt([overlap(e) for e in evals], 2),
                 fmt(vs_greedy)]
        if ref:
            if label == ref[0]:
                cells.append('0')
            elif len(ref_times) < len(evals):
                sys.exit(f'ablation_table.py: row "{label}" has more seeds than the reference')
            else:
                # one folder (a planner): against every reference seed; else seed k against k
                pairs = ([(row_times[0], r) for r in ref_times] if len(evals) == 1
                         else zip(row_times, ref_times))
                cells.append(fmt([st.mean(a - b for a, b in zip(t, r)) for t, r in pairs]))
        timed = [rj for rj in runs if rj and rj.get('env_steps')]
        walls = [rj['wall_s'] for rj in timed]
        per_step = [1000.0 * rj['wall_s'] / rj['env_steps'] for rj in timed]
        cells += [fmt(walls, 0) if walls else '', fmt(per_step) if per_step else '']
        print('| ' + ' | '.join(cells) + ' |')
    print(f'| greedy frontier planner | | {total([greedy], "success")} / {len(keys)} | '
          f'{total([greedy], "truncated")} | {st.mean(gt):.1f} | {overlap(greedy):.2f} | 0 |'
          + (' |' if ref else '') + ' | |')

if __name__ == '__main__':
    main()
