"""Trained runs from Python: sert.load_run and sert.evaluate.

    run = sert.load_run("models/paper-small")
    run.networks                      # {"shared.shared.0.weight": ndarray [128, 828], ...}
    run.policy.act(obs, mask, uav=0)  # the greedy move of `sert eval` on that observation
    sert.evaluate(run="models/paper-small", episodes=100, seed=7)  # metrics.csv's columns

The policy evaluates the run's primary networks with SERT's own C++ forward pass, so on the
observation and mask ``sert eval`` uses (sert.policy_actions builds them) it returns the same
move, bit for bit. Observations are in the run's encoding (``run.observation``: build the
environment with ``sert.parallel_env(..., **run.env_kwargs)``).
"""

import numpy as np

from . import _sert
from . import checks
from .parallel_env import _overrides


class Policy:
    """Greedy policy of a trained run: argmax over the action mask of Q(obs, ·)."""

    def __init__(self, core):
        self._core = core
        self.obs = core.obs
        self.safe_moves = core.safe_moves
        self.obs_size = core.obs_size
        self.num_uavs = core.num_uavs

    def act(self, obs, action_mask=None, uav=None):
        """obs: one observation (with ``uav=``, its slot), an array [uavs, obs_size] or
        [envs, uavs, obs_size] (rows are UAV slots), or a dict {"uav_<i>": obs} as
        parallel_env returns; action_mask alike with 4 entries per row (None: every move).
        Returns an int, an int32 array, or a dict {agent: move}."""
        if isinstance(obs, dict):
            out = {}
            for agent, o in obs.items():
                i = _slot(agent)
                m = None if action_mask is None else _mask_of(action_mask, agent)
                out[agent] = int(self._core.act(np.asarray(o, dtype=np.float32), m, i))
            return out
        mask = None if action_mask is None else np.asarray(action_mask, dtype=np.uint8)
        return self._core.act(np.asarray(obs, dtype=np.float32), mask, _uav(uav))

    def q_values(self, obs, uav=None):
        """Q(obs, ·) [..., 4] (float32), the rows as in act."""
        return self._core.q_values(np.asarray(obs, dtype=np.float32), _uav(uav))


def _uav(uav):
    return None if uav is None else checks.integer("uav", uav, 0, 63)


def _slot(agent):
    if not isinstance(agent, str) or not agent.startswith("uav_") or not agent[4:].isdigit():
        raise ValueError(f"unknown agent {agent!r}: expected uav_<i>")
    return int(agent[4:])


def _mask_of(masks, agent):
    m = masks[agent]
    if isinstance(m, dict):
        m = m["action_mask"]
    return np.asarray(m, dtype=np.uint8)


class Run:
    """A trained run directory of ``sert train``: config, networks and greedy policy."""

    def __init__(self, path, fleet=None):
        fleet = 0 if fleet is None else checks.integer("fleet", fleet, 1, 64)
        self._core = _sert.RunPolicy(checks.path("path", path), fleet)
        self.path = self._core.run_dir
        self.algo = self._core.algo
        self.config_toml = self._core.config_toml
        self.metadata = dict(self._core.metadata)
        self.networks = {k: v for k, v in self._core.networks().items()}
        self.policy = Policy(self._core)
        o = self._core.obs
        self.observation = o.frame
        self.env_kwargs = {"observation": o.frame, "obs_kind": o.kind,
                           "window_radius": o.window_radius, "coarse_block": o.coarse_block,
                           "coarse_radius": o.coarse_radius}
        if o.idle_input:  # only where set, so the keyword reads as before for other runs
            self.env_kwargs["idle_input"] = True


def load_run(path, fleet=None):
    """Loads a run directory (a bank run: its member for ``fleet``, default the largest)."""
    return Run(path, fleet)


def evaluate(run=None, planner=None, preset=None, scenario=None, overrides=None, episodes=100,
             seed=1, algo=None, loop_guard=False, lookahead=0, move_prior=None):
    """The episodes of ``sert eval --run RUN`` or ``sert simulate --planner NAME`` (the same
    seeds and scenario rules: a run flies its own scenario unless ``preset`` / ``scenario`` is
    given; ``algo="sert-dqn+"`` for fault-tolerant execution; ``loop_guard=True`` is
    ``sert eval --loop-guard``; ``lookahead=K`` is ``sert eval --lookahead K``;
    ``move_prior=BETA`` is ``sert eval --move-prior BETA``) as {column: ndarray} in
    metrics.csv's order: episode, seed, then every metric."""
    if isinstance(run, Run):
        run = run.path
    return dict(_sert.evaluate(checks.text("planner", planner, allow_none=True) or "",
                               checks.path("run", run, allow_none=True) or "",
                               checks.text("algo", algo, allow_none=True) or "",
                               checks.text("preset", preset, allow_none=True) or "",
                               checks.path("scenario", scenario, allow_none=True) or "",
                               _overrides(overrides),
                               checks.integer("episodes", episodes, 1, 100_000_000),
                               checks.seed(seed), checks.flag("loop_guard", loop_guard),
                               checks.integer("lookahead", lookahead, 0, 100_000),
                               checks.number("move_prior", move_prior, 0, 100, allow_none=True)))
