#!/usr/bin/env python3
"""A CleanRL-style DQN with one network shared by every UAV, trained on sert.VectorEnv
(issue 16): the shape of a learner people write in Python, on SERT's coverage world.

    make python && export PYTHONPATH=$PWD/build/release/python
    /usr/bin/python3 examples/python/dqn_shared.py            # paper-small, 1-3 minutes

Each UAV is an independent learner on its own reward (the paper's local rewards); the shared
Q-network sees the UAV's observation (by default the `window` encoding of SERT's default
learner, world/observation.h: a fixed-size window around the UAV with frontier hints) and its
index one-hot, as SERT's own shared network does. It trains on the shaped rewards (every new
cell pays; the paper's table pays them only at the last step), which a short run needs; the
evaluation metrics do not depend on the rewards. Illegal moves are masked in both the
epsilon-greedy choice and the bootstrap. Transitions of an episode cut by the endurance
(truncated) are dropped: VectorEnv auto-resets, so their next observation is the new
episode's. At the end the greedy network flies the evaluation episodes of `sert eval --seed`
and is printed beside `sert eval` of the committed SERT-DQN model (models/paper-small) and
the greedy planner on the same episodes.
"""

import argparse
import os
import random
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import sert


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", default="paper-small")
    p.add_argument("--rewards", default="shaped",
                   help="reward preset to train on (paper: new cells pay only at the last step)")
    p.add_argument("--observation", default="window",
                   help="absolute | egocentric | window (SERT's default learner's encoding)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--total-steps", type=int, default=3000, help="vector steps (x num_envs)")
    p.add_argument("--learning-rate", type=float, default=1e-3)
    p.add_argument("--buffer-size", type=int, default=100_000)
    p.add_argument("--gamma", type=float, default=0.95)
    p.add_argument("--tau", type=float, default=0.01, help="soft target update rate")
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--start-e", type=float, default=1.0)
    p.add_argument("--end-e", type=float, default=0.05)
    p.add_argument("--exploration-fraction", type=float, default=0.5)
    p.add_argument("--learning-starts", type=int, default=200, help="vector steps")
    p.add_argument("--eval-episodes", type=int, default=100)
    p.add_argument("--eval-seed", type=int, default=7)
    p.add_argument("--sert-run", default=os.path.join(os.path.dirname(__file__), "..", "..",
                                                      "models", "paper-small"),
                   help="run whose `sert eval` is printed beside ours ('' to skip)")
    return p.parse_args()


class QNetwork(nn.Module):
    def __init__(self, obs_size, uavs):
        super().__init__()
        self.uavs = uavs
        self.net = nn.Sequential(nn.Linear(obs_size + uavs, 128), nn.ReLU(),
                                 nn.Linear(128, 64), nn.ReLU(), nn.Linear(64, 4))

    def forward(self, obs, uav):
        return self.net(torch.cat([obs, F.one_hot(uav, self.uavs).float()], dim=-1))


def masked_argmax(q, mask):
    return q.masked_fill(mask == 0, -1e9).argmax(dim=-1)


class Replay:
    """Per-UAV transitions (obs, uav, action, reward, next obs, next mask, done)."""

    def __init__(self, size, obs_size):
        self.obs = np.zeros((size, obs_size), np.float32)
        self.next_obs = np.zeros((size, obs_size), np.float32)
        self.next_mask = np.zeros((size, 4), np.uint8)
        self.uav = np.zeros(size, np.int64)
        self.action = np.zeros(size, np.int64)
        self.reward = np.zeros(size, np.float32)
        self.done = np.zeros(size, np.float32)
        self.size, self.pos, self.full = size, 0, False

    def add(self, obs, uav, action, reward, next_obs, next_mask, done):
        n = len(obs)
        idx = (self.pos + np.arange(n)) % self.size
        self.obs[idx], self.uav[idx], self.action[idx] = obs, uav, action
        self.reward[idx], self.next_obs[idx], self.next_mask[idx] = reward, next_obs, next_mask
        self.done[idx] = done
        self.full = self.full or self.pos + n >= self.size
        self.pos = (self.pos + n) % self.size

    def sample(self, batch, rng):
        idx = rng.integers(self.size if self.full else self.pos, size=batch)
        t = torch.from_numpy
        return (t(self.obs[idx]), t(self.uav[idx]), t(self.action[idx]), t(self.reward[idx]),
                t(self.next_obs[idx]), t(self.next_mask[idx]), t(self.done[idx]))


def evaluate(q_net, preset, observation, episodes, seed):
    """The greedy network on `sert eval --seed SEED`'s episodes: success rate, coverage time."""
    env = sert.parallel_env(preset=preset, seed=seed, observation=observation)
    successes, times = 0, []
    for k in range(episodes):
        obs, infos = env.reset(seed=seed) if k == 0 else env.reset()
        while env.agents:
            agents = env.agents
            o = torch.from_numpy(np.stack([obs[a] for a in agents]))
            u = torch.tensor([int(a[4:]) for a in agents])
            m = torch.from_numpy(np.stack([infos[a]["action_mask"] for a in agents]))
            with torch.no_grad():
                acts = masked_argmax(q_net(o, u), m).tolist()
            obs, _, _, _, infos = env.step(dict(zip(agents, acts)))
        metrics = env.episode_metrics()
        successes += int(metrics["success"])
        times.append(metrics["coverage_time_s"])
    return successes / episodes, float(np.mean(times))


def main():
    args = parse_args()
    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(args.seed)

    envs = sert.VectorEnv(preset=args.preset, num_envs=args.num_envs, seed=args.seed,
                          overrides={"rewards.preset": args.rewards},
                          observation=args.observation)
    E, N, S = envs.num_envs, envs.num_uavs, envs.obs_size
    q_net = QNetwork(S, N)
    target = QNetwork(S, N)
    target.load_state_dict(q_net.state_dict())
    optimizer = torch.optim.Adam(q_net.parameters(), lr=args.learning_rate)
    replay = Replay(args.buffer_size, S)
    uav_ids = torch.arange(N).repeat(E)
    start = time.time()

    obs, info = envs.reset()
    returns = []
    for step in range(args.total_steps):
        frac = min(1.0, step / (args.exploration_fraction * args.total_steps))
        epsilon = args.start_e + frac * (args.end_e - args.start_e)
        alive = info["alive"].astype(bool).copy()
        mask = info["action_mask"].copy()
        with torch.no_grad():
            q = q_net(torch.from_numpy(obs.reshape(E * N, S)), uav_ids)
            greedy = masked_argmax(q, torch.from_numpy(mask.reshape(E * N, 4))).numpy()
        actions = greedy.reshape(E, N).astype(np.int32)
        explore = rng.random((E, N)) < epsilon
        actions[explore] = envs.sample_actions(rng)[explore]
        prev_obs = obs.copy()

        next_obs, rewards, terms, truncs, info = envs.step(actions)

        keep = alive & ~truncs.astype(bool)[:, None]
        e_idx, u_idx = np.nonzero(keep)
        replay.add(prev_obs[e_idx, u_idx], u_idx, actions[e_idx, u_idx], rewards[e_idx, u_idx],
                   next_obs[e_idx, u_idx], info["action_mask"][e_idx, u_idx],
                   terms[e_idx].astype(np.float32))
        for e in np.flatnonzero(terms | truncs):
            returns.append(float(info["episode_return"][e]))

        if step >= args.learning_starts:
            o, u, a, r, no, nm, d = replay.sample(args.batch_size, rng)
            with torch.no_grad():  # double DQN over the legal next moves
                best = masked_argmax(q_net(no, u), nm)
                next_q = target(no, u).gather(1, best[:, None]).squeeze(1)
                td_target = r + args.gamma * next_q * (1.0 - d)
            pred = q_net(o, u).gather(1, a[:, None]).squeeze(1)
            loss = F.mse_loss(pred, td_target)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            with torch.no_grad():
                for p, tp in zip(q_net.parameters(), target.parameters()):
                    tp.mul_(1.0 - args.tau).add_(args.tau * p)
        if step % 500 == 0 and returns:
            print(f"step {step * E:>7} transitions/UAV  episodes {len(returns):>5}  "
                  f"mean return (last 100) {np.mean(returns[-100:]):7.2f}  eps {epsilon:.2f}  "
                  f"{time.time() - start:5.1f} s", flush=True)

    success, cov = evaluate(q_net, args.preset, args.observation, args.eval_episodes,
                            args.eval_seed)
    print(f"\n{args.preset}: {args.eval_episodes} evaluation episodes, seed {args.eval_seed} "
          f"(trained {time.time() - start:.0f} s)")
    print(f"  {'policy':<34} {'success':>8} {'coverage time':>14}")
    print(f"  {'dqn_shared.py (this script)':<34} {100 * success:7.1f}% {cov:12.1f} s")
    rows = []
    if args.sert_run:
        rows.append((f"sert eval --run {os.path.relpath(args.sert_run)}",
                     sert.evaluate(run=args.sert_run, episodes=args.eval_episodes,
                                   seed=args.eval_seed)))
    rows.append(("sert simulate --planner greedy",
                 sert.evaluate(planner="greedy", preset=args.preset, episodes=args.eval_episodes,
                               seed=args.eval_seed)))
    for name, cols in rows:
        print(f"  {name:<34} {100 * cols['success'].mean():7.1f}% "
              f"{cols['coverage_time_s'].mean():12.1f} s")


if __name__ == "__main__":
    main()
