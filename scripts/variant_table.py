#!/usr/bin/env python3
"""Two training recipes of scripts/fleet-study against each other, on the same episodes.

usage: scripts/variant_table.py BASE.csv VARIANT.csv [SEEDS]

BASE.csv and VARIANT.csv are family_table.py --csv files of one fleet size (row, seed, size,
family, episode, coverage_time_s, success), e.g. fleet-u5.csv (5 UAVs in training) and
fleetd-u5.csv (a fleet drawn per episode). SEEDS (comma-separated; default: those in both)
picks the training seeds compared. Prints, per row (free, guard, plus, plusguard) and size, the
missions each recipe finished out of the same episodes, and per family the variant − base
coverage time paired per seed on the episodes both finished, averaged over the seeds (± the 95 %
Student-t interval over the seeds where there are three or more).
"""
import os
import statistics as st
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ablation_table import interval  # noqa: E402
from family_table import FAMILIES, from_csv  # noqa: E402

ROWS = ['free', 'guard', 'plus', 'plusguard']


def read(path):
    """{(row, seed, size, family): {episode: (coverage_time_s, success)}}."""
    return {key: {e: (t, int(ok)) for e, t, ok in episodes}
            for key, episodes in from_csv(path).items()}


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    base, variant = read(sys.argv[1]), read(sys.argv[2])
    both = {k[1] for k in base} & {k[1] for k in variant}
    seeds = sorted(both)
    if len(sys.argv) == 4:
        try:
            seeds = sorted(int(s) for s in sys.argv[3].split(','))
        except ValueError:
            sys.exit(f'variant_table.py: SEEDS must be comma-separated integers, e.g. 1,2 '
                     f'(got {sys.argv[3]!r})')
    missing = [s for s in seeds if s not in both]
    if missing:
        sys.exit(f'variant_table.py: seeds {missing} are not in both files')
    print(f'Variant − base, training seeds {", ".join(map(str, seeds))}\n')
    print('| row | size | finished: base | variant | ' + ' | '.join(FAMILIES) + ' |')
    print('|---|---|---|---|' + '---|' * len(FAMILIES))
    for row in ROWS:
        for size in sorted({k[2] for k in base if k[0] == row}):
            done_b = done_v = total = 0
            cells = []
            for fam in FAMILIES:
                diffs = []
                for k in seeds:
                    b, v = base.get((row, k, size, fam)), variant.get((row, k, size, fam))
                    if not b or not v:
                        continue
                    done_b += sum(s for _, s in b.values())
                    done_v += sum(s for _, s in v.values())
                    total += len(b)
                    paired = [v[e][0] - b[e][0] for e in b if b[e][1] and v.get(e, (0, 0))[1]]
                    if paired:
                        diffs.append(st.mean(paired))
                if not diffs:
                    cells.append('–')
                elif len(diffs) < 3:
                    cells.append(f'{st.mean(diffs):+.0f}')
                else:
                    cells.append(f'{st.mean(diffs):+.0f} ± {interval(diffs):.0f}')
            if total:
                print(f'| {row} | {size} | {done_b}/{total} | {done_v}/{total} | ' +
                      ' | '.join(cells) + ' |')


if __name__ == '__main__':
    main()
