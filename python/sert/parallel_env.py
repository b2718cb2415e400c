"""sert.parallel_env: one coverage world with PettingZoo's ParallelEnv conventions.

Written to PettingZoo's Parallel API and its test suite (parallel_api_test, api_test on
parallel_to_aec, seed_test, state_test), without depending on PettingZoo: ``possible_agents``
/ ``agents`` (names ``uav_<i>``), ``reset(seed=None, options=None) -> (observations,
infos)``, ``step(actions) -> (observations, rewards, terminations, truncations, infos)`` with
dicts keyed by the agents that were live before the step, ``observation_space(agent)`` /
``action_space(agent)`` (the same object every call; gymnasium spaces where gymnasium is
importable, sert.spaces' stand-ins otherwise), ``state()`` in ``state_space``, ``render()``,
``close()``. A UAV that fails (or returns to the UGV) is terminated in that step's dicts and
leaves ``agents``; at the end of the episode every live agent is terminated (coverage
complete) or truncated (endurance spent) and ``agents`` is empty. Legal moves are
``infos[agent]["action_mask"]`` (int8 [4]: up, down, left, right, as gymnasium's
``Discrete.sample(mask)`` takes them).

Every action in ``action_space`` is accepted: a masked move acts as the world's rules say for
a blocked move (DESIGN.md §2 "Moves"): the UAV hovers for the step and receives the collision
reward. A move off the grid counts as a collision with an obstacle (the grid's edge is a
wall; ``collisions_obstacle`` in the metrics); a move into a known obstacle that
``mask_known_obstacles`` masks is a move into that obstacle. ``strict=True`` refuses a masked
move with a ValueError instead, as the command line refuses a plan that asks for one.

Seeding follows ``sert simulate``: after ``reset(seed=S)`` the k-th episode is the CLI's
episode k of ``--seed S`` (the same obstacles, starts and faults), and a reset without a seed
moves to the next episode of the stream. ``options`` may be None or a dict; the environment
reads no option, so a non-empty dict is ignored with a warning.

Decisions are sequential in SERT (DESIGN.md §2): UAV i sees the targets UAVs j < i chose in
the same step. ``step`` takes the joint action at once, so the observations it returns show
no targets; ``planner_actions`` and ``policy_actions`` choose in index order on a copy of
the world, as ``sert simulate`` and ``sert eval`` do.
"""

import warnings
from collections.abc import Mapping

import numpy as np

from . import _sert
from . import checks
from .data_files import resolve_map
from .spaces import Box, Discrete


def _overrides(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        out = []
        for k, v in overrides.items():
            if isinstance(v, bool):
                v = "true" if v else "false"
            elif isinstance(v, str):
                v = '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
            elif isinstance(v, (list, tuple)):
                v = "[" + ", ".join(str(x) for x in v) + "]"
            out.append(f"{k}={v}")
        return out
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, (list, tuple)) and all(isinstance(o, str) for o in overrides):
        return list(overrides)
    raise ValueError(f"overrides = {overrides!r}: expected a dict {{key: value}}, a 'key=value' "
                     "string or a list of them")


def load_scenario(preset="paper-small", scenario=None, overrides=None, run=None, map=None):
    """A validated scenario: a preset name, a TOML file (``scenario=``) or a trained run's own
    scenario (``run=``, as ``sert eval --run`` flies it), with ``map=`` a map file or a sample
    map's name (``sert ... --map``: sets map.file before the overrides) and overrides given as
    ``{"fleet.uavs": 3}`` or ``["fleet.uavs=3"]`` (``sert ... --set``)."""
    sets = _overrides(overrides)
    if map is not None:
        sets = _overrides({"map.file": resolve_map(checks.path("map", map))}) + sets
    if run is not None:
        return _sert.load_run_scenario(checks.path("run", getattr(run, "path", run)), sets)
    if scenario is not None:
        return _sert.load_scenario("", checks.path("scenario", scenario), sets)
    return _sert.load_scenario(checks.text("preset", preset, allow_none=True) or "", "", sets)


def obs_options(observation="absolute", obs_kind="local", window_radius=4, coarse_block=3,
                coarse_radius=4, idle_input=False):
    """The learner's observation encoding (world/observation.h; README "Learning"); the radii
    and block take learner.window_radius's, coarse_block's and coarse_radius's ranges, and
    ``idle_input`` is learner.idle_input (the window frame only)."""
    return _sert.ObsOptions(checks.text("observation", observation),
                            checks.text("obs_kind", obs_kind),
                            checks.integer("window_radius", window_radius, 1, 32),
                            checks.integer("coarse_block", coarse_block, 1, 32),
                            checks.integer("coarse_radius", coarse_radius, 0, 32),
                            checks.flag("idle_input", idle_input))


def _check_seed(seed):
    return checks.seed(seed)


def _obs_bounds(obs, uavs):
    low = -1.0 if obs.frame == "window" else 0.0
    return low, float(max(uavs, 1))


class ParallelEnv:
    """See the module documentation; build it with ``sert.parallel_env(...)``."""

    metadata = {"render_modes": ["ansi", "rgb_array"], "name": "sert_coverage_v0",
                "is_parallelizable": True}

    def __init__(self, preset="paper-small", scenario=None, overrides=None, seed=0,
                 observation="absolute", obs_kind="local", window_radius=4, coarse_block=3,
                 coarse_radius=4, render_mode=None, run=None, map=None, strict=False,
                 idle_input=False):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: expected None, 'ansi' or 'rgb_array'")
        self.render_mode = render_mode
        self.strict = checks.flag("strict", strict)
        _check_seed(seed)
        self.scenario = load_scenario(preset, scenario, overrides, run, map)
        self.obs = obs_options(observation, obs_kind, window_radius, coarse_block, coarse_radius,
                               idle_input)
        self._core = _sert.CoreEnv(self.scenario, self.obs, int(seed))
        n = self._core.num_uavs
        self.possible_agents = [f"uav_{i}" for i in range(n)]
        self.agents = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        low, high = _obs_bounds(self.obs, n)
        self.observation_spaces = {a: Box(low, high, (self._core.obs_size,))
                                   for a in self.possible_agents}
        self.action_spaces = {a: Discrete(4) for a in self.possible_agents}
        self.state_space = Box(0.0, 1.0, (self._core.state_size,))

    @property
    def unwrapped(self):
        return self

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    def _check_agent(self, agent):
        if agent not in self._index:
            raise ValueError(f"unknown agent {agent!r} (agents are {', '.join(self.possible_agents)})")
        return self._index[agent]

    def observation_space(self, agent):
        self._check_agent(agent)
        return self.observation_spaces[agent]

    def action_space(self, agent):
        self._check_agent(agent)
        return self.action_spaces[agent]

    def reset(self, seed=None, options=None):
        if options is not None and not isinstance(options, Mapping):
            raise ValueError(f"options = {options!r}: expected None or a dict (sert's "
                             "environment reads no option)")
        if options:
            warnings.warn(f"reset(options={dict(options)!r}): sert's environment reads no "
                          "option; ignored", stacklevel=2)
        if seed is not None:
            self._core.seed(_check_seed(seed))
        obs, infos, self.agents = self._core.reset()
        return obs, infos

    def step(self, actions):
        if not isinstance(actions, dict):
            raise ValueError(f"actions = {actions!r}: expected a dict {{agent: move}}")
        obs, rewards, terms, truncs, infos, self.agents = self._core.step(actions, self.strict)
        return obs, rewards, terms, truncs, infos

    def state(self):
        """The UGV's global state (observation.h): UAV position planes, covered, obstacles,
        endurance left."""
        return self._core.state()

    @property
    def episode_seed(self):
        """The seed the current episode was reset with (planners::EpisodeSeed)."""
        return self._core.episode_seed

    @property
    def covered_cells(self):
        return self._core.covered_count

    def episode_metrics(self):
        """The current episode's metrics so far, as metrics.csv's columns (complete once the
        episode has ended; the lower bound included)."""
        return dict(self._core.episode_metrics())

    def last_step(self):
        """What each UAV that acted did in the last step (the columns of ``sert simulate
        --trace``): pos (row, col) after the step, action, blocked, reward, connected."""
        out = {}
        for i, a in enumerate(self.possible_agents):
            s = self._core.last_step(i)
            if s["acted"]:
                out[a] = s
        return out

    def render(self):
        if self.render_mode is None:
            warnings.warn("render() without a render_mode: pass render_mode='ansi' or 'rgb_array'")
            return None
        codes = self._core.cell_codes()
        if self.render_mode == "ansi":
            return render_ascii(codes)
        return render_rgb(codes)

    def close(self):
        pass


_CHARS = {0: ".", 1: "o", 2: "#", 3: "G"}
_COLORS = {0: (235, 235, 235), 1: (140, 200, 140), 2: (40, 40, 40), 3: (90, 120, 220)}
_UAV_COLORS = [(220, 60, 60), (230, 150, 30), (160, 60, 200), (30, 170, 190), (200, 80, 140),
               (120, 120, 30), (60, 90, 160), (150, 90, 60)]


def render_ascii(codes):
    """Rows of the grid: '.' uncovered, 'o' covered, '#' obstacle, 'G' the UGV, digit UAV i."""
    lines = []
    for row in codes:
        lines.append("".join(str(c - 10) if c >= 10 else _CHARS[int(c)] for c in row))
    return "\n".join(lines) + "\n"


def render_rgb(codes, cell_px=16):
    """An RGB image (uint8 [rows * cell_px, cols * cell_px, 3]) of the same grid."""
    rows, cols = codes.shape
    img = np.zeros((rows, cols, 3), dtype=np.uint8)
    for c, color in _COLORS.items():
        img[codes == c] = color
    for i, color in enumerate(_UAV_COLORS):
        img[codes == 10 + i] = color
    return np.repeat(np.repeat(img, cell_px, axis=0), cell_px, axis=1)


def parallel_env(preset="paper-small", scenario=None, overrides=None, seed=0, **kwargs):
    """A :class:`ParallelEnv` (PettingZoo's factory-function convention)."""
    return ParallelEnv(preset=preset, scenario=scenario, overrides=overrides, seed=seed, **kwargs)


def _live(env):
    if not isinstance(env, ParallelEnv):
        raise ValueError("expected a sert.parallel_env(...) environment")
    if not env.agents:
        raise ValueError("the episode has ended (or not begun): call reset() first")


def planner_actions(env, planner="greedy"):
    """The joint action planner ``planner`` (greedy, boustrophedon, random, ...) chooses in
    env's current step, {agent: move}. The planner is built at its first call on ``env`` and
    begins each later episode, so following it from a reset replays ``sert simulate``."""
    _live(env)
    acts = env._core.planner_actions(str(planner))
    return {a: int(acts[i]) for i, a in enumerate(env.possible_agents) if acts[i] >= 0}


def policy_actions(env, policy):
    """The joint action a trained run's ``policy`` (sert.load_run(...).policy) chooses in env's
    current step, as ``sert eval`` flies it: UAVs in index order, each on its observation in
    the run's encoding (with the targets of the UAVs before it) and its action mask (the legal
    moves, or with learner.safe_moves the ones not known to be blocked), via policy.act."""
    _live(env)
    if not all(hasattr(policy, k) for k in ("act", "obs", "safe_moves")):
        raise ValueError(f"policy = {policy!r}: expected a trained run's policy "
                         "(sert.load_run(...).policy)")
    d = env._core.decision()
    out = {}
    for i, agent in enumerate(env.possible_agents):
        if not d.alive(i):
            continue
        obs = d.observe(i, policy.obs)
        mask = d.policy_mask(i, policy.safe_moves, policy.obs)
        bits = np.array([(mask >> m) & 1 for m in range(4)], dtype=np.uint8)
        a = int(policy.act(obs, bits, uav=i))
        d.choose(i, a)
        out[agent] = a
    return out


def lower_bound(env):
    """The coverage lower bound of the current episode (DESIGN.md §2; planners/lower_bound.h):
    {"steps", "seconds", "free_reachable", "distinct_starts", "fleet", "area_term",
    "distance_term"}."""
    if not isinstance(env, ParallelEnv):
        raise ValueError("expected a sert.parallel_env(...) environment")
    return dict(env._core.lower_bound())
