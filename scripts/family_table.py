#!/usr/bin/env python3
"""Tables of a learned model against the planners on every layout family (scripts/general-study).

usage: scripts/family_table.py EVAL_DIR [--csv OUT.csv]
       scripts/family_table.py RESULTS.csv

EVAL_DIR holds one `sert eval` / `sert simulate` folder per row, size and family, named
ROW-SIZE-FAMILY, where ROW is a planner (`greedy`, `rollout-latency`, `rollout`, each with the
suffix `loss` under comm loss) or a learned row with its training seed, `TAG-kK` (TAG: `free`,
`guard`, `plus`, `plusguard`). All folders of one size and family share their episodes. `--csv`
writes the per-episode coverage times and successes as one CSV (row, seed, size, family,
episode, coverage_time_s, success), which this script reads back instead of the folders.
Prints, per condition, the planners' mean coverage times, the learned rows' mean over training
seeds (missions finished, where not all), and the learned − greedy difference paired on the
episodes, with its 95 % Student-t interval over the seeds.
"""
import csv
import os
import re
import statistics as st
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ablation_table import interval, load  # noqa: E402

FAMILIES = ['open', 'rooms', 'offices', 'shelves', 'blocks', 'caves']
CONDITIONS = [
    # (title, learned tag, greedy row, planner rows)
    ('No faults, without the loop guard', 'free', 'greedy', ['rollout-latency', 'rollout']),
    ('No faults, with the loop guard', 'guard', 'greedy', []),
    ('Random comm loss 10 % / 5–15 steps, SERT-DQN+', 'plus', 'greedyloss',
     ['rollout-latencyloss', 'rolloutloss']),
    ('Random comm loss 10 % / 5–15 steps, SERT-DQN+ with the loop guard', 'plusguard',
     'greedyloss', []),
]
NAME = re.compile(r'^(?P<row>[a-z-]+?)(?:-k(?P<seed>\d+))?-(?P<size>\d+)-(?P<family>[a-z]+)$')


def from_folders(root):
    """{(row, seed, size, family): [(episode, time, success)]} from ROW[-kK]-SIZE-FAMILY."""
    data = {}
    for name in sorted(os.listdir(root)):
        m = NAME.match(name)
        path = os.path.join(root, name)
        if not m or m['family'] not in FAMILIES or not os.path.exists(
                os.path.join(path, 'metrics.csv')):
            continue  # another file, or an evaluation still running
        episodes = load(path)
        key = (m['row'], int(m['seed'] or 0), int(m['size']), m['family'])
        data[key] = [(int(k), float(e['coverage_time_s']), float(e['success']))
                     for k, e in sorted(episodes.items(), key=lambda kv: int(kv[0]))]
    return data


def from_csv(path):
    data = {}
    with open(path, newline='') as f:
        for r in csv.DictReader(f):
            key = (r['row'], int(r['seed']), int(r['size']), r['family'])
            data.setdefault(key, []).append(
                (int(r['episode']), float(r['coverage_time_s']), float(r['success'])))
    return data


def write_csv(data, path):
    with open(path, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['row', 'seed', 'size', 'family', 'episode', 'coverage_time_s', 'success'])
        for (row, seed, size, family), episodes in sorted(data.items()):
            for k, t, s in episodes:
                w.writerow([row, seed, size, family, k, f'{t:g}', f'{s:g}'])


def planner_cell(data, row, size, family):
    episodes = data.get((row, 0, size, family))
    return f'{st.mean(t for _, t, _ in episodes):.0f}' if episodes else '–'


def learned_cells(data, tag, greedy_row, size, family, seeds):
    greedy = data.get((greedy_row, 0, size, family))
    runs = [data.get((tag, s, size, family)) for s in seeds]
    if greedy is None or any(r is None for r in runs):
        return '–', '–'
    means, diffs, done, total = [], [], 0, 0
    for run in runs:
        assert [k for k, _, _ in run] == [k for k, _, _ in greedy], 'not the same episodes'
        means.append(st.mean(t for _, t, _ in run))
        diffs.append(st.mean(t - g for (_, t, _), (_, g, _) in zip(run, greedy)))
        done += int(sum(s for _, _, s in run))
        total += len(run)
    finished = '' if done == total else f' ({done}/{total})'
    spread = f' ± {interval(diffs):.0f}' if len(diffs) > 1 else ''
    return f'{st.mean(means):.0f}{finished}', f'{st.mean(diffs):+.0f}{spread}'.replace('-', '−')


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith('-'):
        sys.exit(__doc__.split('\n\n')[1])
    source = args[0]
    data = from_csv(source) if source.endswith('.csv') else from_folders(source)
    if '--csv' in args:
        write_csv(data, args[args.index('--csv') + 1])
    for title, tag, greedy_row, planners in CONDITIONS:
        seeds = sorted({s for (row, s, _, _) in data if row == tag})
        sizes = sorted({z for (row, _, z, _) in data if row == tag})
        if not seeds:
            continue
        print(f'\n{title} ({len(seeds)} training seeds: {", ".join(map(str, seeds))})\n')
        print('| | ' + ' | '.join(FAMILIES) + ' |')
        print('|---|' + '---|' * len(FAMILIES))
        for size in sizes:
            print(f'| {size} × {size}, greedy | ' +
                  ' | '.join(planner_cell(data, greedy_row, size, f) for f in FAMILIES) + ' |')
            for p in planners:
                print(f'| {size} × {size}, {p.removesuffix("loss")} | ' +
                      ' | '.join(planner_cell(data, p, size, f) for f in FAMILIES) + ' |')
            cells = [learned_cells(data, tag, greedy_row, size, f, seeds) for f in FAMILIES]
            print(f'| {size} × {size}, general | ' + ' | '.join(c[0] for c in cells) + ' |')
            print(f'| {size} × {size}, general − greedy, paired | ' +
                  ' | '.join(c[1] for c in cells) + ' |')


if __name__ == '__main__':
    main()
