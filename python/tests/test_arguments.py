"""Arguments from Python are checked before they reach C++: a value of the wrong type or out
of range is a ValueError of one line naming the argument (never truncated, parsed from a
string, wrapped to another value, or a multi-line pybind11 TypeError), seeds have the
command line's range, and a VectorEnv that cannot fit in memory is refused before it is
built."""

import subprocess
import sys
import unittest

import numpy as np

from helpers import HAVE_SERT, PAPER_SMALL_RUN, needs_module

if HAVE_SERT:
    import sert


def one_line_value_error(test, call, pattern):
    with test.assertRaises(ValueError) as c:
        call()
    message = str(c.exception)
    test.assertNotIn("\n", message)
    test.assertRegex(message, pattern)


@needs_module
class ArgumentTypesTest(unittest.TestCase):
    def test_integers_are_integers_not_floats_strings_or_bools(self):
        for value, shown in ((2.7, "2.7"), (2.0, "2.0"), ("4", "'4'"), (True, "True"),
                             (None, "None")):
            one_line_value_error(self, lambda: sert.VectorEnv(num_envs=value),
                                 rf"^num_envs = {shown}: expected an integer in 1\.\.1000000$")
        one_line_value_error(self, lambda: sert.VectorEnv(num_envs=2, threads=1.5),
                             r"^threads = 1\.5: expected an integer")
        one_line_value_error(self, lambda: sert.evaluate(planner="greedy", episodes=2.5),
                             r"^episodes = 2\.5: expected an integer in 1\.\.100000000$")
        one_line_value_error(self, lambda: sert.evaluate(planner="greedy", episodes="3"),
                             r"^episodes = '3'")
        one_line_value_error(self, lambda: sert.evaluate(planner="greedy", loop_guard="yes"),
                             r"^loop_guard = 'yes': expected True or False$")
        one_line_value_error(self, lambda: sert.evaluate(planner="greedy", lookahead=-1),
                             r"^lookahead = -1: expected an integer in 0\.\.100000$")
        # numpy integers are integers.
        venv = sert.VectorEnv(num_envs=np.int64(2), seed=np.uint64(3))
        self.assertEqual(venv.num_envs, 2)

    def test_strings_and_paths_are_strings(self):
        one_line_value_error(self, lambda: sert.parallel_env(observation=5),
                             r"^observation = 5: expected a string$")
        one_line_value_error(self, lambda: sert.parallel_env(preset=["paper-small"]),
                             r"^preset = \['paper-small'\]: expected a string$")
        one_line_value_error(self, lambda: sert.load_run(7), r"^path = 7: expected a path")
        one_line_value_error(self, lambda: sert.load_run(PAPER_SMALL_RUN, fleet="2"),
                             r"^fleet = '2': expected an integer in 1\.\.64$")

    def test_observation_sizes_have_the_learners_ranges(self):
        # 10^6 once reached std::vector's max_size() message.
        one_line_value_error(self, lambda: sert.parallel_env(observation="window",
                                                            window_radius=10**6),
                             r"^window_radius = 1000000: expected an integer in 1\.\.32$")
        one_line_value_error(self, lambda: sert.VectorEnv(num_envs=2, coarse_radius=-1),
                             r"^coarse_radius = -1: expected an integer in 0\.\.32$")
        with self.assertRaisesRegex(ValueError, "expected 1..32, 1..32, 0..32"):
            sert._sert.ObsOptions("window", "local", 10**6, 3, 4)

    def test_containers_are_what_each_call_takes(self):
        env = sert.parallel_env(seed=0)
        env.reset()
        # Each once a multi-line pybind11 TypeError or a message naming no argument.
        for bad in ("x", [0, 1], None):
            one_line_value_error(self, lambda: env.step(bad),
                                 r"^actions = .*: expected a dict \{agent: move\}$")
        one_line_value_error(self, lambda: sert.parallel_env(overrides=5),
                             r"^overrides = 5: expected a dict \{key: value\}, a 'key=value' "
                             r"string or a list of them$")
        one_line_value_error(self, lambda: sert.evaluate(planner="greedy", overrides=[1]),
                             r"^overrides = \[1\]")
        one_line_value_error(self, lambda: sert.policy_actions(env, "x"),
                             r"^policy = 'x': expected a trained run's policy")

    def test_policy_slots_are_integers(self):
        run = sert.load_run(PAPER_SMALL_RUN)
        obs = np.zeros(run.policy.obs_size, dtype=np.float32)
        one_line_value_error(self, lambda: run.policy.act(obs, uav="0"),
                             r"^uav = '0': expected an integer in 0\.\.63$")


@needs_module
class SeedsTest(unittest.TestCase):
    def test_seeds_have_the_command_lines_range(self):
        # 2^63 .. 2^64 - 1 cannot be replayed with sert simulate --seed.
        for seed in (2**63, 2**64 - 1, -1, "7", 7.0):
            pattern = r"^seed = .*: expected an integer in 0\.\.2\^63 - 1 \(as sert simulate --seed\)$"
            one_line_value_error(self, lambda: sert.parallel_env(seed=seed), pattern)
            one_line_value_error(self, lambda: sert.VectorEnv(num_envs=2, seed=seed), pattern)
            one_line_value_error(self, lambda: sert.evaluate(planner="greedy", episodes=1,
                                                             seed=seed), pattern)
        env = sert.parallel_env(seed=2**63 - 1)
        env.reset()
        one_line_value_error(self, lambda: env.reset(seed=2**63), r"^seed = 9223372036854775808")


@needs_module
class VectorActionsTest(unittest.TestCase):
    def test_actions_past_int32_are_refused_not_wrapped(self):
        venv = sert.VectorEnv(preset="paper-small", num_envs=3, seed=0)
        obs = venv.obs.copy()
        legal = venv.sample_actions(np.random.default_rng(1)).astype(np.int64)
        k = int(legal[1, 0])
        # Each once wrapped to move k (or to another move) by the cast to int32.
        for dtype, big in ((np.int64, 2**32 + k), (np.int64, -2**32 + k), (np.uint64, 2**64 - 1),
                           (np.uint32, 2**31 + k)):
            acts = legal.astype(dtype)
            acts[1, 0] = big
            with self.assertRaisesRegex(ValueError,
                                        rf"^VectorEnv\.step: env 1: action {acts[1, 0]} of uav_0: "
                                        r"expected a move 0\.\.3$"):
                venv.step(acts)
            np.testing.assert_array_equal(venv.obs, obs)  # no env moved
        # The same moves in any integer type step alike.
        for dtype in (np.int8, np.uint8, np.int16, np.int64, np.uint64):
            a = sert.VectorEnv(preset="paper-small", num_envs=3, seed=0)
            b = sert.VectorEnv(preset="paper-small", num_envs=3, seed=0)
            a.step(legal.astype(np.int32))
            b.step(legal.astype(dtype))
            np.testing.assert_array_equal(a.obs, b.obs)
            np.testing.assert_array_equal(a.rewards, b.rewards)


@needs_module
class VectorEnvMemoryTest(unittest.TestCase):
    def test_a_vector_env_that_cannot_fit_is_refused_before_it_is_built(self):
        # In a child process under a 3 GB address-space limit: a million environments need
        # more, a few fit.
        code = (
            "import resource, sys\n"
            "resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
            "import sert\n"
            "sert.VectorEnv(preset='paper-small', num_envs=4)\n"
            "try:\n"
            "    sert.VectorEnv(preset='paper-small', num_envs=10**6)\n"
            "except ValueError as e:\n"
            "    print(e)\n"
            "    sys.exit(0)\n"
            "sys.exit('no ValueError')\n")
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        self.assertRegex(p.stdout.strip(),
                         r"^num_envs = 1000000: the environments need about \d+\.\d\d GB; this "
                         r"process can take \d+\.\d\d GB more")


if __name__ == "__main__":
    unittest.main()
