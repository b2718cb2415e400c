"""scripts/ablation_table.py on hand-made evaluation folders: the means, the intervals over
seeds, the pairing by episode and by seed, the loop-guard siblings, and its errors."""
import csv
import math
import os
import subprocess
import sys
import tempfile
import unittest

SOURCE = os.environ.get('SERT_SOURCE_DIR',
                        os.path.join(os.path.dirname(__file__), '..', '..'))
SCRIPT = os.path.join(SOURCE, 'scripts', 'ablation_table.py')
COLUMNS = ['episode', 'success', 'truncated', 'coverage_time_s', 'overlap_cells']


def write_eval(folder, times, truncated=None):
    """A metrics.csv with one row per episode: coverage time, and success unless truncated."""
    os.makedirs(folder, exist_ok=True)
    truncated = truncated or [0] * len(times)
    with open(os.path.join(folder, 'metrics.csv'), 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for k, (t, cut) in enumerate(zip(times, truncated)):
            w.writerow([k, 0 if cut else 1, cut, t, 2])


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


def cells(table, label):
    for line in table.splitlines():
        parts = [p.strip() for p in line.strip('|').split('|')]
        if parts[0] == label:
            return parts
    raise AssertionError(f'no row {label!r} in\n{table}')


class AblationTable(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name
        write_eval(f'{self.d}/greedy', [130, 130, 130])
        # reference: seed means 120 and 122; the variant: 121 and 125 (paired +1, +3).
        write_eval(f'{self.d}/ref-s1-guard', [120, 120, 120])
        write_eval(f'{self.d}/ref-s2-guard', [122, 122, 122])
        write_eval(f'{self.d}/ref-s1', [120, 120, 1800], truncated=[0, 0, 1])
        write_eval(f'{self.d}/ref-s2', [122, 122, 122])
        write_eval(f'{self.d}/var-s1', [121, 121, 121])
        write_eval(f'{self.d}/var-s2', [125, 125, 125])

    def tearDown(self):
        self.tmp.cleanup()

    def test_means_intervals_and_pairing(self):
        p = run('--greedy', f'{self.d}/greedy', '--ref', 'ref',
                f'ref={self.d}/ref-s1-guard,{self.d}/ref-s2-guard',
                f'var={self.d}/var-s1,{self.d}/var-s2')
        self.assertEqual(p.returncode, 0, p.stderr)
        ref = cells(p.stdout, 'ref')
        var = cells(p.stdout, 'var')
        # t(1) = 12.706 times the standard error over two seeds: stdev(120, 122) / sqrt(2) = 1
        half = 12.706
        self.assertEqual(ref[1], '2')
        self.assertEqual(ref[2], '6 / 6')
        self.assertEqual(ref[3], '0 (1 without the guard)')  # the plain sibling's loop
        self.assertEqual(ref[4], f'121.0 ± {half:.1f}')
        self.assertEqual(ref[6], f'−9.0 ± {half:.1f}')  # against greedy, paired
        self.assertEqual(var[3], '0')  # no -guard folders: no siblings to count
        self.assertEqual(var[4], f'123.0 ± {12.706 * math.sqrt(8.0) / math.sqrt(2):.1f}')
        # paired with the reference seed by seed: +1 and +3, whose standard error is 1 too
        self.assertEqual(var[7], f'2.0 ± {half:.1f}')
        self.assertIn('| greedy frontier planner |', p.stdout)

    def test_other_episodes_are_refused(self):
        write_eval(f'{self.d}/short', [120, 120])
        p = run('--greedy', f'{self.d}/greedy', f'x={self.d}/short')
        self.assertNotEqual(p.returncode, 0)
        self.assertIn('short: not the episodes of', p.stderr)

    def test_unknown_reference_and_missing_folder(self):
        p = run('--greedy', f'{self.d}/greedy', '--ref', 'nope', f'var={self.d}/var-s1')
        self.assertNotEqual(p.returncode, 0)
        self.assertIn('--ref "nope" is not one of the rows', p.stderr)
        p = run('--greedy', f'{self.d}/greedy', f'var={self.d}/absent')
        self.assertNotEqual(p.returncode, 0)
        self.assertIn('absent: no metrics.csv', p.stderr)


VARIANT = os.path.join(SOURCE, 'scripts', 'variant_table.py')


def write_family_csv(path, rows):
    """A family_table.py --csv file from (row, seed, size, family, episode, time, success)."""
    with open(path, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['row', 'seed', 'size', 'family', 'episode', 'coverage_time_s', 'success'])
        w.writerows(rows)


class VariantTable(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        d = self.tmp.name
        self.base, self.variant = f'{d}/base.csv', f'{d}/variant.csv'
        # Seeds 1-3 on rooms at 15: the variant is +10, +20, +30 s per seed on the episodes
        # both finished; seed 1's episode 1 is unfinished in the variant (not paired).
        base, variant = [], []
        for k, delta in ((1, 10), (2, 20), (3, 30)):
            for e in range(2):
                base.append(['free', k, 15, 'rooms', e, 100, 1])
                done = 0 if (k == 1 and e == 1) else 1
                variant.append(['free', k, 15, 'rooms', e, 100 + delta if done else 9999, done])
        write_family_csv(self.base, base)
        write_family_csv(self.variant, variant)

    def tearDown(self):
        self.tmp.cleanup()

    def run_table(self, *args):
        return subprocess.run([sys.executable, VARIANT, self.base, self.variant, *args],
                              capture_output=True, text=True)

    def test_finished_missions_and_paired_differences(self):
        p = self.run_table()
        self.assertEqual(p.returncode, 0, p.stderr)
        row = cells(p.stdout, 'free')
        self.assertEqual(row[1:4], ['15', '6/6', '5/6'])
        # +20 ± t(2) * stdev(10, 20, 30) / sqrt(3) = 4.303 * 10 / 1.732 = 24.8
        self.assertEqual(row[4 + 1], '+20 ± 25')  # rooms
        self.assertEqual(row[4], '–')  # open: no episodes
        p = self.run_table('1,2')
        self.assertEqual(cells(p.stdout, 'free')[4 + 1], '+15')  # two seeds: no interval

    def test_a_seed_missing_from_one_file_is_refused(self):
        p = self.run_table('1,4')
        self.assertNotEqual(p.returncode, 0)
        self.assertIn('seeds [4] are not in both files', p.stderr)

    def test_seeds_that_are_not_integers_are_refused_in_one_line(self):
        p = self.run_table('1 2')
        self.assertNotEqual(p.returncode, 0)
        self.assertEqual(p.stderr.strip().count('\n'), 0, p.stderr)
        self.assertIn("SEEDS must be comma-separated integers, e.g. 1,2 (got '1 2')", p.stderr)


if __name__ == '__main__':
    unittest.main()
