"""Trained runs from Python (issue 16): sert.load_run's networks, and its policy flying
`sert eval`'s episodes action for action (models/paper-small: a shared window-frame SERT-DQN
network; a MADQN run with per-UAV networks trained here for a few episodes), with
sert.evaluate giving eval's metrics.csv."""

import os
import unittest

import numpy as np

from helpers import (HAVE_SERT, PAPER_SMALL_RUN, SOURCE_DIR, TempDirCase, needs_cli, needs_module,
                     read_csv, run_cli)

if HAVE_SERT:
    import sert


def policy_trace(env, policy, seed, episodes):
    rows = []
    env.reset(seed=seed)
    for k in range(episodes):
        if k > 0:
            env.reset()
        step = 0
        while env.agents:
            env.step(sert.policy_actions(env, policy))
            for agent, s in env.last_step().items():
                rows.append((k, step, int(agent[4:]), s["pos"][0], s["pos"][1],
                             sert.MOVES[s["action"]], int(s["blocked"])))
            step += 1
    return rows


@needs_module
@needs_cli
class RunsTest(TempDirCase):
    def compare_with_eval(self, run_dir, seed, episodes):
        run = sert.load_run(run_dir)
        out = os.path.join(self.tmp, "eval")
        trace = os.path.join(self.tmp, "eval.csv")
        code, _, err = run_cli("eval", "--run", run_dir, "--episodes", str(episodes),
                               "--seed", str(seed), "--out", out, "--trace", trace)
        self.assertEqual(code, 0, err)
        cli = [(int(r["episode"]), int(r["step"]), int(r["uav"]), int(r["row"]), int(r["col"]),
                r["action"], int(r["blocked"])) for r in read_csv(trace)]
        env = sert.parallel_env(run=run, seed=seed, **run.env_kwargs)
        py = policy_trace(env, run.policy, seed, episodes)
        self.assertGreater(len(cli), 0)
        self.assertEqual(py, cli)
        metrics = read_csv(os.path.join(out, "metrics.csv"))
        cols = sert.evaluate(run=run_dir, episodes=episodes, seed=seed)
        self.assertEqual(list(cols), list(metrics[0].keys()))
        for k, row in enumerate(metrics):
            self.assertEqual(int(cols["seed"][k]), int(row.pop("seed")))
            for name, text in row.items():
                self.assertEqual(float(cols[name][k]), float(text), (k, name))
        return run, env

    def test_paper_small_model_flies_eval_action_for_action(self):
        run, env = self.compare_with_eval(PAPER_SMALL_RUN, seed=7, episodes=5)
        self.assertEqual(run.algo, "sert-dqn")
        self.assertEqual(run.observation, "window")
        w = run.networks["shared.shared.0.weight"]
        self.assertEqual(w.dtype, np.float32)
        self.assertEqual(w.shape, (128, run.policy.obs_size + 8))  # obs + UAV one-hot
        self.assertEqual(run.networks["shared.shared.2.weight"].shape, (4, 64))
        # The first UAV of a step sees no earlier targets: policy.act on the env's own
        # observation dict then gives policy_actions' move for it.
        obs, infos = env.reset(seed=7)
        d = env._core.decision()
        bits = d.policy_mask(0, run.policy.safe_moves, run.policy.obs)
        mask = {"uav_0": np.array([(bits >> m) & 1 for m in range(4)], dtype=np.uint8)}
        acts = run.policy.act({"uav_0": obs["uav_0"]}, mask)
        self.assertEqual(acts["uav_0"], sert.policy_actions(env, run.policy)["uav_0"])
        # Q-values in numpy from run.networks match the C++ forward pass to rounding.
        x = np.concatenate([obs["uav_0"], np.eye(8, dtype=np.float32)[0]])
        h = x
        for k in range(3):
            h = run.networks[f"shared.shared.{k}.weight"] @ h + run.networks[f"shared.shared.{k}.bias"]
            if k < 2:
                h = np.maximum(h, 0)
        np.testing.assert_allclose(run.policy.q_values(obs["uav_0"], uav=0), h, rtol=1e-4,
                                   atol=1e-4)

    def evaluate_matches_eval(self, folder, cli_options, columns, episodes=5, **options):
        """sert.evaluate(**options) on PAPER_SMALL_RUN gives `sert eval CLI_OPTIONS`'s metrics
        in `columns`, episode by episode (seed 7); returns evaluate's columns."""
        out = os.path.join(self.tmp, folder)
        code, _, err = run_cli("eval", "--run", PAPER_SMALL_RUN, "--episodes", str(episodes),
                               "--seed", "7", *cli_options, "--out", out)
        self.assertEqual(code, 0, err)
        metrics = read_csv(os.path.join(out, "metrics.csv"))
        cols = sert.evaluate(run=PAPER_SMALL_RUN, episodes=episodes, seed=7, **options)
        self.assertEqual(len(metrics), episodes)
        for k, row in enumerate(metrics):
            for name in columns:
                self.assertEqual(float(cols[name][k]), float(row[name]), (k, name))
        return cols

    def test_evaluate_with_the_loop_guard_matches_eval(self):
        cols = self.evaluate_matches_eval(
            "guarded", ["--loop-guard"],
            ("coverage_time_s", "overlap_cells", "loop_guard_overrides"), episodes=10,
            loop_guard=True)
        self.assertIn("loop_guard_overrides", cols)
        with self.assertRaisesRegex(Exception, "loop_guard applies to a run"):
            sert.evaluate(planner="greedy", preset="paper-small", episodes=1, loop_guard=True)

    def test_evaluate_with_the_lookahead_matches_eval(self):
        self.evaluate_matches_eval("lookahead", ["--lookahead", "100000"],
                                   ("coverage_time_s", "overlap_cells", "success"),
                                   lookahead=100000)
        with self.assertRaisesRegex(Exception, "lookahead applies to a run"):
            sert.evaluate(planner="greedy", preset="paper-small", episodes=1, lookahead=5)

    def test_evaluate_with_a_move_prior_matches_eval(self):
        self.evaluate_matches_eval("prior", ["--move-prior", "2.5"],
                                   ("coverage_time_s", "overlap_cells", "success"), move_prior=2.5)
        with self.assertRaisesRegex(Exception, "move_prior applies to a run"):
            sert.evaluate(planner="greedy", preset="paper-small", episodes=1, move_prior=1)
        for bad in (-0.5, 101, float("nan"), "1", True):
            with self.assertRaisesRegex(ValueError,
                                        r"move_prior = .*: expected a number in 0\.\.100"):
                sert.evaluate(run=PAPER_SMALL_RUN, episodes=1, move_prior=bad)

    def test_tiny_madqn_run_with_per_uav_networks(self):
        run_dir = os.path.join(self.tmp, "madqn")
        code, _, err = run_cli("train", "--preset", "paper-small", "--algo", "madqn",
                               "--learner-preset", "dqn-window", "--episodes", "4", "--seed", "3", "--threads", "1",
                               "--set", "learner.shared_network=false",
                               "--set", "learner.observation=\"egocentric\"",
                               "--set", "learner.learning_starts=8", "--out", run_dir)
        self.assertEqual(code, 0, err)
        run, _ = self.compare_with_eval(run_dir, seed=2, episodes=3)
        self.assertEqual(run.env_kwargs["obs_kind"], "local-only")
        self.assertIn("uav1.uav1.0.weight", run.networks)
        self.assertEqual(run.networks["uav0.uav0.0.weight"].shape[1], 5 * 81 + 2)
        with self.assertRaisesRegex(Exception, "move_prior = 1 adds the window observation's"):
            sert.evaluate(run=run_dir, episodes=1, move_prior=1)

    def test_a_run_over_several_grid_sides_flies_a_map_of_its_own(self):
        # train.grid_sides names the run's training grids: evaluate with a map.file override
        # flies that map, as `sert eval --map` does (both were refused, naming the sides).
        run_dir = os.path.join(self.tmp, "sides")
        code, _, err = run_cli("train", "--preset", "paper-small", "--learner-preset", "dqn-window",
                               "--episodes", "2", "--seed", "1", "--threads", "1",
                               "--set", "train.grid_sides=[4, 5]",
                               "--set", "learner.mixer_state=\"summary\"", "--out", run_dir)
        self.assertEqual(code, 0, err)
        floor = os.path.join(SOURCE_DIR, "maps", "floor_small.map")
        out = os.path.join(self.tmp, "floor")
        code, _, err = run_cli("eval", "--run", run_dir, "--map", floor, "--loop-guard",
                               "--episodes", "2", "--seed", "1", "--out", out)
        self.assertEqual(code, 0, err)
        metrics = read_csv(os.path.join(out, "metrics.csv"))
        cols = sert.evaluate(run=run_dir, overrides=[f'map.file="{floor}"'], episodes=2, seed=1,
                             loop_guard=True)
        for k, row in enumerate(metrics):
            for name in ("coverage_time_s", "overlap_cells", "success"):
                self.assertEqual(float(cols[name][k]), float(row[name]), (k, name))

    def test_a_run_with_the_idle_input_flies_eval_action_for_action(self):
        # learner.idle_input: the observation has one scalar more, the environment a run
        # makes from env_kwargs holds it, and the policy flies eval's moves. The shared
        # network takes no UAV index (learner.uav_id_input = false, as models/general-fleet):
        # its input is the observation alone (once read as 8 inputs short). Its Q-values add
        # the move prior (learner.move_prior) as the C++ networks' do.
        run_dir = os.path.join(self.tmp, "idle")
        code, _, err = run_cli("train", "--preset", "paper-small", "--learner-preset", "dqn-window",
                               "--episodes", "3", "--seed", "2", "--threads", "1",
                               "--set", "learner.idle_input=true",
                               "--set", "learner.uav_id_input=false",
                               "--set", "learner.move_prior=0.5", "--out", run_dir)
        self.assertEqual(code, 0, err)
        run, env = self.compare_with_eval(run_dir, seed=3, episodes=3)
        self.assertTrue(run.env_kwargs["idle_input"])
        self.assertEqual(run.policy.obs_size, 821)
        self.assertEqual(run.networks["shared.shared.0.weight"].shape[1], 821)
        obs, _ = env.reset(seed=3)
        self.assertEqual(obs["uav_0"].shape, (821,))
        self.assertEqual(obs["uav_0"][-1], 0.0)  # no step taken yet
        self.assertNotIn("idle_input", sert.load_run(PAPER_SMALL_RUN).env_kwargs)
        with self.assertRaisesRegex(ValueError, "idle_input = True is a scalar of the window"):
            sert.parallel_env(idle_input=True)

    def test_act_on_batches(self):
        run = sert.load_run(PAPER_SMALL_RUN)
        venv = sert.VectorEnv(preset="paper-small", num_envs=3, seed=0, **run.env_kwargs)
        acts = run.policy.act(venv.obs, venv.action_mask)
        self.assertEqual(acts.shape, (3, 2))
        for e in range(3):
            for i in range(2):
                self.assertEqual(acts[e, i], run.policy.act(venv.obs[e, i], venv.action_mask[e, i],
                                                            uav=i))
                self.assertEqual(venv.action_mask[e, i, acts[e, i]], 1)
        with self.assertRaisesRegex(ValueError, "expected \\(..., 820\\)"):
            run.policy.act(np.zeros((2, 5), dtype=np.float32))


if __name__ == "__main__":
    unittest.main()
