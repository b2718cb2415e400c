"""sert.VectorEnv (issue 16): shapes and dtypes of its preallocated buffers, each env equal
to sert.parallel_env's episodes of the documented seeds (auto-reset included), and the same
results for any thread count."""

import unittest

import numpy as np

from helpers import HAVE_SERT, needs_module

if HAVE_SERT:
    import sert


@needs_module
class VectorEnvTest(unittest.TestCase):
    def test_buffers_are_preallocated_and_rewritten_in_place(self):
        venv = sert.VectorEnv(preset="paper-large", num_envs=8, seed=1)
        obs, info = venv.reset()
        self.assertEqual(obs.shape, (8, 5, 5 * 225 + 2))
        self.assertEqual(obs.dtype, np.float32)
        self.assertEqual(info["action_mask"].shape, (8, 5, 4))
        self.assertEqual(info["action_mask"].dtype, np.uint8)
        rng = np.random.default_rng(0)
        out = venv.step(venv.sample_actions(rng))
        self.assertIs(out[0], obs)  # the same arrays every call
        self.assertIs(out[4], info)
        self.assertEqual(out[1].shape, (8, 5))
        self.assertEqual(out[1].dtype, np.float32)
        self.assertEqual(out[2].shape, (8,))
        self.assertEqual(venv.single_observation_space.shape, (5 * 225 + 2,))
        self.assertEqual(venv.single_action_space.n, 4)

    def same_as(self, venv, e, env, obs, infos):
        for i, a in enumerate(env.possible_agents):
            if a in env.agents:
                self.assertEqual(venv.alive[e, i], 1)
                np.testing.assert_array_equal(venv.obs[e, i], obs[a])
                np.testing.assert_array_equal(venv.action_mask[e, i], infos[a]["action_mask"])
            else:
                self.assertEqual(venv.alive[e, i], 0)
                self.assertEqual(venv.action_mask[e, i].sum(), 0)

    def test_each_env_replays_the_parallel_envs_episodes_with_auto_reset(self):
        # paper-fig15 has failures: agents leave mid-episode.
        E, S, e = 3, 21, 1
        venv = sert.VectorEnv(preset="paper-fig15", num_envs=E, seed=S)
        rng = np.random.default_rng(5)
        for j in range(3):
            # Env e's j-th episode is the parallel env's episode j * E + e of the same seed.
            env = sert.parallel_env(preset="paper-fig15")
            obs, infos = env.reset(seed=S)
            for _ in range(j * E + e):
                obs, infos = env.reset()
            while True:
                self.same_as(venv, e, env, obs, infos)
                acts = venv.sample_actions(rng)
                live = [a for a in env.possible_agents if a in env.agents]
                obs, rewards, terms, truncs, infos = env.step(
                    {a: int(acts[e, int(a[4:])]) for a in live})
                venv.step(acts)
                for a in live:
                    self.assertEqual(venv.rewards[e, int(a[4:])], np.float32(rewards[a]))
                if not env.agents:
                    self.assertEqual(bool(venv.truncations[e]), all(truncs.values()))
                    self.assertEqual(bool(venv.terminations[e]), not all(truncs.values()))
                    self.assertEqual(venv.info["episode_length"][e], env._core.step_count)
                    break
                self.assertEqual(venv.terminations[e] + venv.truncations[e], 0)

    def test_random_legal_actions_are_uniform_over_the_legal_moves(self):
        venv = sert.VectorEnv(preset="paper-small", num_envs=16, seed=0)
        # Exactly uniform over k = 0..11 for every set of legal moves.
        for bits in range(1, 16):
            venv.legal_bits[...] = bits  # the buffer is writable; reset() rewrites it
            moves = [m for m in range(4) if bits >> m & 1]
            counts = np.zeros(4, dtype=int)
            for k in range(12):
                a = venv.kth_legal(np.full((16, 2), k, dtype=np.uint8))
                counts += np.bincount(a.ravel(), minlength=4)
            self.assertEqual([counts[m] for m in moves], [12 * 32 // len(moves)] * len(moves))
            self.assertEqual(counts.sum(), 12 * 32)
        venv.reset()
        rng = np.random.default_rng(3)
        for _ in range(300):
            a = venv.sample_actions(rng)
            self.assertTrue(np.all(np.take_along_axis(venv.action_mask, a[..., None], 2) == 1))
            venv.step(a)

    def test_thread_count_does_not_change_results(self):
        runs = []
        for threads in (1, 2, 3):
            venv = sert.VectorEnv(preset="paper-small", num_envs=10, seed=4, threads=threads)
            rng = np.random.default_rng(8)
            total = np.zeros((10, 2), dtype=np.float64)
            for _ in range(200):
                venv.step(venv.sample_actions(rng))
                total += venv.rewards
            runs.append((venv.obs.copy(), total))
        for obs, total in runs[1:]:
            np.testing.assert_array_equal(obs, runs[0][0])
            np.testing.assert_array_equal(total, runs[0][1])


if __name__ == "__main__":
    unittest.main()
