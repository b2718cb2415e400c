"""sert.VectorEnv: many coverage worlds stepped in C++ per call (after envpool).

    venv = sert.VectorEnv(preset="paper-small", num_envs=256, seed=0)
    obs, info = venv.reset()                      # obs [E, N, obs_size] float32
    obs, rew, term, trunc, info = venv.step(acts)  # acts: integer array [E, N]

Every array lives in a buffer allocated once and rewritten in place by each call (copy what
you keep): ``obs`` [E, N, obs_size] float32, ``rewards`` [E, N] float32 (each UAV's reward of
the step), ``terminations`` / ``truncations`` [E] bool-like uint8 (the step ended the
episode: coverage complete or every UAV out / endurance spent), and ``info`` holding
``action_mask`` [E, N, 4] uint8 (legal moves; zeros for UAVs not alive), ``alive`` [E, N]
``legal_bits`` [E, N] uint8 (the same moves as bits: bit m = move m), and, valid where an
episode just ended, ``episode_return``, ``episode_length``,
``episode_success`` and ``episode_coverage_time`` [E]. An env whose episode ended is reset
in the same call (auto-reset): obs and masks hold its new episode's first observation.
Actions of UAVs that are not alive are ignored; a masked or out-of-range action of an alive
UAV, or any value an int32 cannot hold, raises ValueError before any env moves. ``num_envs``
(1..10^6), ``threads`` (1..64) and ``seed`` (0..2^63 - 1) must be integers, and environments
that would need more memory than the process can take are refused before any is built. Env e's j-th episode is
planners::EpisodeSeed(seed, j * E + e), whatever ``threads``.
"""

import numpy as np

from . import _sert
from . import checks
from .parallel_env import load_scenario, obs_options, _check_seed, _obs_bounds
from .spaces import Box, Discrete


def _kth_legal_table():
    table = np.zeros((16, 12), dtype=np.int32)  # [legal bits, draw] -> move (0: none legal)
    for bits in range(1, 16):
        moves = [m for m in range(4) if bits >> m & 1]
        for r in range(12):
            table[bits, r] = moves[r % len(moves)]
    return table


_KTH_LEGAL = _kth_legal_table()


class VectorEnv:
    def __init__(self, preset="paper-small", num_envs=64, seed=0, scenario=None, overrides=None,
                 observation="absolute", obs_kind="local", window_radius=4, coarse_block=3,
                 coarse_radius=4, threads=1, map=None, idle_input=False):
        seed = _check_seed(seed)
        num_envs = checks.integer("num_envs", num_envs, 1, 1_000_000)
        threads = checks.integer("threads", threads, 1, 64)
        self.scenario = load_scenario(preset, scenario, overrides, map=map)
        self.obs_opts = obs_options(observation, obs_kind, window_radius, coarse_block,
                                    coarse_radius, idle_input)
        self._core = _sert.VectorEnv(self.scenario, self.obs_opts, num_envs, seed, threads)
        self.num_envs = self._core.num_envs
        self.num_uavs = self._core.num_uavs
        self.obs_size = self._core.obs_size
        self._seed = int(seed)
        b = self._core.buffers()
        self.obs = b["obs"]
        self.rewards = b["rewards"]
        self.terminations = b["terminations"]
        self.truncations = b["truncations"]
        self.action_mask = b["action_mask"]
        self.alive = b["alive"]
        self.legal_bits = b["legal_bits"]
        self.info = {k: b[k] for k in ("action_mask", "legal_bits", "alive", "episode_return",
                                       "episode_length", "episode_success",
                                       "episode_coverage_time")}
        low, high = _obs_bounds(self.obs_opts, self.num_uavs)
        self.single_observation_space = Box(low, high, (self.obs_size,))
        self.single_action_space = Discrete(4)
        self._step = self._core.step

    def reset(self, seed=None):
        """Restarts every env (from episode 0 of ``seed``'s stream when given)."""
        if seed is not None:
            self._seed = _check_seed(seed)
        self._core.reset(self._seed)
        return self.obs, self.info

    def step(self, actions):
        actions = np.asarray(actions)
        if actions.dtype.kind not in "iu":
            raise ValueError(f"VectorEnv.step: actions of dtype {actions.dtype}: expected integers 0..3")
        self._step(actions)
        return self.obs, self.rewards, self.terminations, self.truncations, self.info

    def sample_actions(self, rng):
        """Uniformly random legal actions [E, N] (int32) from numpy Generator ``rng``."""
        return self.kth_legal(self.draw_k(rng))

    def draw_k(self, rng):
        """Uniform draws k in 0..11 [E, N] (uint8) for kth_legal."""
        k = rng.random(self.legal_bits.shape, dtype=np.float32)
        k *= 12.0
        k = k.astype(np.uint8)
        np.minimum(k, 11, out=k)  # 12 u may round up to 12.0 in float32
        return k

    def kth_legal(self, k):
        """The (k mod count)-th legal move of each UAV [E, N] (int32), k [E, N] in 0..11: for
        uniform k every legal move is equally likely (12 is a multiple of 1, 2, 3 and 4)."""
        return _KTH_LEGAL[self.legal_bits, k]

    def close(self):
        pass
