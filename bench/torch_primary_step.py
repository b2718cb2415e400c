#!/usr/bin/python3
"""Times the primary-network training step of nn_bench (BM_PrimaryTrainStep) in PyTorch.

For the speed comparison of DESIGN.md §4: batch 64, MLP in -> 128 -> 64 -> 4 (ReLU, linear
output), target network forward on the next states, max over actions, TD target, MSE on the
taken actions, backward, Adam (lr 5e-4). float32, one thread. Inputs are the same kind of
sparse 0/1 planes (5 planes of a 5x5 or 15x15 grid), cycled over 8 batches.

Run with Debian's python3-torch:  /usr/bin/python3 bench/torch_primary_step.py [--reps N]
                                   [--clock wall|cpu]
Prints one line per size:          torch_primary_step in=125 median_us=123.4
"""
import argparse
import statistics
import time

import torch
import torch.nn.functional as F

BATCH, ACTIONS, BATCHES, GAMMA = 64, 4, 8, 0.99


def local_states(grid, gen):
    cells = grid * grid
    x = torch.zeros(BATCH, 5 * cells)
    for b in range(BATCH):
        x[b, torch.randint(cells, (1,), generator=gen)] = 1  # own position
        for _ in range(2):  # two other UAVs
            x[b, cells + torch.randint(cells, (1,), generator=gen)] = 1
        x[b, 2 * cells + torch.randint(cells, (1,), generator=gen)] = 1  # a chosen target
        covered = 0.02 + 0.58 * torch.rand(1, generator=gen).item()
        x[b, 3 * cells:4 * cells] = (torch.rand(cells, generator=gen) < covered).float()
        x[b, 4 * cells:5 * cells] = (torch.rand(cells, generator=gen) < 0.03).float()
    return x


def mlp(n_in):
    return torch.nn.Sequential(torch.nn.Linear(n_in, 128), torch.nn.ReLU(),
                               torch.nn.Linear(128, 64), torch.nn.ReLU(),
                               torch.nn.Linear(64, ACTIONS))


def median_step_us(n_in, grid, reps, warmup, clock):
    gen = torch.Generator().manual_seed(2)
    online, target = mlp(n_in), mlp(n_in)
    target.load_state_dict(online.state_dict())
    optimizer = torch.optim.Adam(online.parameters(), lr=5e-4)
    batches = []
    for _ in range(BATCHES):
        batches.append((local_states(grid, gen), local_states(grid, gen),
                        torch.randint(ACTIONS, (BATCH, 1), generator=gen),
                        torch.where(torch.rand(BATCH, generator=gen) < 0.5, 1.0, -0.5)))

    def step(k):
        x, x_next, actions, rewards = batches[k % BATCHES]
        with torch.no_grad():
            y = rewards + GAMMA * target(x_next).max(dim=1).values
        taken = online(x).gather(1, actions).squeeze(1)
        loss = F.mse_loss(taken, y)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()

    for k in range(warmup):
        step(k)
    times = []
    for k in range(reps):
        start = clock()
        step(k)
        times.append((clock() - start) / 1000.0)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=2000, help="timed steps per size")
    parser.add_argument("--warmup", type=int, default=200, help="untimed steps first")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                        help="wall time, or this thread's CPU time (on a shared machine)")
    args = parser.parse_args()
    clock = time.perf_counter_ns if args.clock == "wall" else time.thread_time_ns
    torch.set_num_threads(1)
    torch.manual_seed(1)
    for n_in, grid in ((125, 5), (1125, 15)):
        us = median_step_us(n_in, grid, args.reps, args.warmup, clock)
        print("torch_primary_step in=%d median_us=%.1f" % (n_in, us), flush=True)


if __name__ == "__main__":
    main()
