"""The protocol shared by `grid redundant` and `grid noisy`: domains that fill with added variables (§4.5).

Per seed, and for every number ``N`` of added variables (0, 4, 8, 16, 32):

1. **Domains.** The seed's training and test layouts are those of every grid experiment (the same draw
   as :func:`factored_skills.experiments.grid_transfer.sample_domains`), observed with the 5 x 5 local
   view plus ``N`` added variables: *redundant* ones (``wallDist1..N``, Manhattan distances from the
   agent to ``N`` wall cells drawn once per domain — every domain draws its own cells, so the same name
   means a different wall in each) or *noisy* ones (``noise1..N``, Normal(10, 10) to 2 dp, redrawn at
   every step). Episode cap 1000 steps (§4.5: "so that the change in performance as additional variables
   are added can be clearly seen").
2. **Factored options** follow the grouping experiment (§4.4.1), the protocol §4.5 says it extends: the
   first training domain's optimal options are learned once and carried on; after each training domain
   the trees are refitted on all logs so far, Algorithm 1 gives φ, Algorithm 2 groups it (t = 50 % by
   default) and the factored options (policies acting on the projected state) are used in the next
   training domain. The factored options after the last training domain — the point of Fig. 4.9 / 4.10 —
   learn in every test domain (earlier task counts are not evaluated there, to save time).
3. **Baselines** in the same test domains with the same random numbers: perfect (the test domain's own
   optimal options), none (Q-learning on primitives) and unfactored (the first training domain's options
   as they are). SMDP Q-learning: γ = 0.9, α = 0.15, ε = 0.05, 500 episodes. Its Q-table is keyed by the
   full observed state (SPEC step 1), noise included; noisy domains run on
   :func:`factoring.smdp_observed.smdp_q_learning_observed`, the fast learner that gives the reference
   learner's results exactly.
4. **DOORMAX** learns every test domain from scratch through the grid OO-MDP of
   :mod:`minigrid_like.oomdp` (Table 4.1: Agent, Key, Door, Wall, plus Goal; touchingN/E/S/W and
   direction). Noisy variables are Sensor objects of that description (their values are unlearnable, and
   since no noisy state ever repeats, DOORMAX never knows a transition and explores at random). Redundant
   variables are left out of the hand-made description, as the dissertation's remark on DOORMAX implies
   (objects must be added by hand): DOORMAX then sees the same OO-MDP for every ``N``, so its run is made
   once per seed and test domain and reported under every ``N`` (``--doormax-include-redundant true``
   adds them as WallDistance objects and runs every ``N``). DOORMAX plans with its own discount
   (``--doormax-gamma``, default 0.95) and learns rewards too.

**Budgets of the noisy experiment.** Noise makes two parts of the protocol expensive, and the noisy
preset trims them (both are recorded in ``summary.json``'s ``args``):

- *DOORMAX* takes about 1 ms per step while it learns a grid domain (its model changes and it replans);
  a 500-episode deterministic run takes about 6 s and is always run in full. In a noisy domain every step
  is a new state (about 0.2 ms per step at N = 8 and 1.2 ms at N = 32, and about 3 KB of flat model), DOORMAX never knows a
  transition, explores at random and rarely reaches the goal, so almost every episode lasts 1000 steps: 500 episodes would be
  500 000 steps per test domain, days of CPU over the preset. ``--doormax-noisy-steps`` caps the steps it
  runs per *noisy* test domain (the noisy preset: 2000, about two whole episodes); the rest of its 500-episode
  curve is filled with the mean return of the episodes run (the last ten at most), and ``summary.json``
  records how many were measured. Learning-curve pictures draw the filled part dashed.
- *Training exploration.* With noise no observation repeats, so the Q-table never generalises and the
  agent explores at random for all 1000 steps of every episode, trying factored options that get stuck
  after a step or two; each of those executions is logged. Over 500 episodes a training domain logs
  40 000-160 000 executions, and refitting the trees on such logs with N continuous noise columns (CART
  scans every distinct value) takes minutes: at N = 32 the fourth refit, on 265 000 executions, took over
  three minutes, and one seed with six training domains would take a quarter of an hour. ``--train-episodes`` sets the exploration episodes per training domain separately
  from the 500 episodes every method learns for in the test domains (the noisy preset: 25, about 25 000
  random steps per training domain). The redundant experiment keeps 500.

Outputs in ``--out``: ``summary.json`` (total reward per method per N with mean and std, all metrics,
the training domains' total reward per task, φ consensus, the share of φ holding added variables, DOORMAX's budget and
unlearnable attributes, findings), ``curves.npz`` (every curve behind every point, described by its
``curves_readme``; the training-domain curves too), ``factored_sets.json`` (per seed, N and task count), ``total_reward_vs_n.png``
(Fig. 4.9 / 4.10, std bars) and ``learning_curves_n<N>.png`` (Appendix C: every method at one N).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from factored_skills.experiments.common import (
    config_of,
    curve_summary,
    format_phi,
    parse_args,
    rng_factory,
    write_json,
    write_npz,
)
from factored_skills.experiments.reporting import STYLES
from factored_skills.experiments.sweep import Sweep
from factoring.doormax import DoormaxAgent, run_agent
from factoring.factorer import OptionFactorer
from factoring.grouping import GroupThreshold
from factoring.options import Option, apply_factoring
from factoring.plots import plot_learning_curves, plot_metric_versus
from factoring.smdp import LearningResult, SMDPConfig, smdp_q_learning
from factoring.smdp_observed import smdp_q_learning_observed
from factoring.sweep import Unit
from factoring.transfer import TransferSetting, baseline_curves, sequential_transfer
from minigrid_like.domain import GridDomain
from minigrid_like.oomdp import GridOODomain
from scenes.grid_layout import GridLayout
from scenes.grid_sampler import sample_suite

__all__ = [
    "AddedRun",
    "AddedVariablesArgs",
    "Kind",
    "NoisyGridDomain",
    "build_domain",
    "doormax_curve",
    "layout_indices",
    "main_for",
    "parse_n_values",
    "report_for",
    "run_unit",
    "smdp_learner",
    "units",
]

Kind = Literal["redundant", "noisy"]
EXPERIMENT_CODE = 45  # dissertation section 4.5; shared by both, so N = 0 is the same run in each
METHODS = ("factored", "perfect", "none", "unfactored", "doormax")
LABELS = {
    "factored": "factored options",
    "perfect": "perfect options",
    "none": "no options",
    "unfactored": "unfactored options",
    "doormax": "DOORMAX (OO-MDP)",
}
PLOT_STYLES = {**STYLES, "factored options": {"color": "tab:blue"}, "DOORMAX (OO-MDP)": {"color": "tab:red"}}
GROUPINGS = {"half": "t = 50 % of a group", "one": "t = 1 variable", "none": "no grouping"}
DOORMAX_FILL_WINDOW = 10


@dataclass(frozen=True)
class AddedVariablesArgs:
    """Redundant / noisy variables (§4.5): 5x5 view plus N added variables, all five methods, cap 1000."""

    seeds: int = 10
    """number of seeds (runs); seed i samples its own training and test domains"""
    n_values: str = "0,4,8,16,32"
    """comma-separated numbers N of added variables"""
    train_domains: int = 6
    """training domains solved one after another (the number of tasks)"""
    test_domains: int = 5
    """test domains every method learns in"""
    view_size: int = 5
    """side of the egocentric local view (3, 5 or 7)"""
    episodes: int = 500
    """episodes of every learning run in a test domain (SMDP Q-learning and DOORMAX alike)"""
    train_episodes: int = 0
    """episodes of exploration in each training domain (0 = as many as --episodes)"""
    max_steps: int = 1000
    """episode cap in primitive steps"""
    gamma: float = 0.9
    """discount factor of SMDP Q-learning"""
    alpha: float = 0.15
    """learning rate"""
    epsilon: float = 0.05
    """epsilon of epsilon-greedy selection"""
    suite_seed: int = 0
    """seed of the 50 + 20 layout suite the domains are drawn from"""
    min_impurity_decrease: float = 0.02
    """CART pruning of every variable's tree (0 = fully grown, the dissertation's unstated default)"""
    branch: str = "any"
    """Algorithm 1 reading: 'any' option column on a path to a 'changed' leaf, or the 'executed' side only"""
    grouping: str = "half"
    """Algorithm 2 threshold: 'half' (t = 50 %), 'one' (t = 1 variable) or 'none'"""
    policy_scope: str = "reachable"
    """where the first domain's option policies are defined before projection: 'reachable' or 'stage'"""
    doormax_noisy_steps: int = 0
    """environment steps DOORMAX runs per noisy test domain (0 = all episodes; deterministic ones always run
    in full); the rest of its curve is filled"""
    doormax_gamma: float = 0.95
    """DOORMAX's planning discount"""
    doormax_k: int = 3
    """DOORMAX's maximum number of effects per effect type"""
    doormax_include_redundant: bool = False
    """describe redundant variables as WallDistance objects in DOORMAX's OO-MDP (run for every N)"""
    threshold: float = 0.0
    """reward level of the time-to-threshold metric (rolling mean, window 10)"""
    out: str = "results/grid-added-variables"
    """output directory"""

    def __post_init__(self) -> None:
        parse_n_values(self.n_values)
        if self.seeds < 1:
            raise ValueError(f"--seeds must be >= 1, got {self.seeds}")
        if self.view_size not in (3, 5, 7):
            raise ValueError(f"--view-size must be 3, 5 or 7, got {self.view_size}")
        if not self.min_impurity_decrease >= 0.0:
            raise ValueError(f"--min-impurity-decrease must be >= 0, got {self.min_impurity_decrease}")
        if self.branch not in ("any", "executed"):
            raise ValueError(f"--branch must be 'any' or 'executed', got {self.branch!r}")
        if self.grouping not in GROUPINGS:
            raise ValueError(f"--grouping must be one of {', '.join(GROUPINGS)}, got {self.grouping!r}")
        if self.policy_scope not in ("reachable", "stage"):
            raise ValueError(f"--policy-scope must be 'reachable' or 'stage', got {self.policy_scope!r}")
        if self.doormax_noisy_steps != 0 and self.doormax_noisy_steps < self.max_steps:
            raise ValueError(
                f"--doormax-noisy-steps must be 0 (no cap) or at least --max-steps ({self.max_steps}) so that "
                f"DOORMAX finishes an episode, got {self.doormax_noisy_steps}"
            )
        if not 0.0 <= self.doormax_gamma < 1.0:
            raise ValueError(f"--doormax-gamma must be in [0, 1), got {self.doormax_gamma}")
        if self.doormax_k < 1:
            raise ValueError(f"--doormax-k must be >= 1, got {self.doormax_k}")
        if self.train_episodes < 0:
            raise ValueError(f"--train-episodes must be >= 0, got {self.train_episodes}")
        SMDPConfig(self.gamma, self.alpha, self.epsilon, self.episodes, self.max_steps)

    @property
    def config(self) -> SMDPConfig:
        """SMDP Q-learning in the test domains."""
        return SMDPConfig(self.gamma, self.alpha, self.epsilon, self.episodes, self.max_steps)

    @property
    def train_config(self) -> SMDPConfig:
        """SMDP Q-learning in the training domains (only ``n_episodes`` may differ)."""
        episodes = self.train_episodes or self.episodes
        return SMDPConfig(self.gamma, self.alpha, self.epsilon, episodes, self.max_steps)

    @property
    def ns(self) -> tuple[int, ...]:
        return parse_n_values(self.n_values)


def parse_n_values(text: str) -> tuple[int, ...]:
    """``'0,4,8'`` -> ``(0, 4, 8)``: distinct non-negative integers in increasing order."""
    try:
        values = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise ValueError(f"--n-values must be comma-separated integers, got {text!r}") from None
    if not values:
        raise ValueError("--n-values needs at least one number")
    if any(v < 0 for v in values) or len(set(values)) != len(values) or values != sorted(values):
        raise ValueError(f"--n-values must be distinct non-negative integers in increasing order, got {text!r}")
    return tuple(values)


# -- domains -----------------------------------------------------------------------------------------


class NoisyGridDomain:
    """A noisy :class:`GridDomain` as a :class:`factoring.smdp_observed.NoisyDomain`.

    Adds :meth:`noise_block`: ``rows`` draws of the noisy variables in one call, the same values as
    ``rows`` successive :meth:`GridDomain.observe` calls (a block of normals from a numpy Generator is the
    same stream as its draws one row at a time; clipping and rounding are element-wise).
    """

    def __init__(self, domain: GridDomain):
        if not domain.noise.n:
            raise ValueError("NoisyGridDomain needs a GridDomain with noisy variables")
        self.domain = domain

    @property
    def variable_names(self) -> tuple[str, ...]:
        return self.domain.variable_names

    @property
    def variable_groups(self) -> Mapping[str, str]:
        return self.domain.variable_groups

    @property
    def n_actions(self) -> int:
        return self.domain.n_actions

    @property
    def deterministic_names(self) -> tuple[str, ...]:
        return self.domain.deterministic_names

    @property
    def deterministic_table(self) -> np.ndarray:
        return self.domain.deterministic_table

    @property
    def colours(self) -> tuple[str, str]:
        return self.domain.colours

    def transition_table(self):
        return self.domain.transition_table()

    def observation_table(self) -> None:
        return None

    def observe(self, state: int, rng: np.random.Generator) -> np.ndarray:
        return self.domain.observe(state, rng)

    def noise_block(self, rng: np.random.Generator, rows: int) -> np.ndarray:
        noise = self.domain.noise
        draws = rng.normal(noise.mean, noise.std, (rows, noise.n))
        return np.round(np.clip(draws, noise.low, noise.high), noise.decimals)

    def options(self) -> Sequence[Option]:
        return self.domain.options()

    def optimal_options(self) -> Sequence[Option]:
        return self.domain.optimal_options()


def layout_indices(suite_seed: int, seed: int, n_train: int, n_test: int) -> tuple[list[int], list[int]]:
    """The seed's training and test layout indices: the draw of ``grid_transfer.sample_domains``."""
    suite = sample_suite(suite_seed)
    if not 1 <= n_train <= len(suite.train):
        raise ValueError(f"--train-domains must be in 1..{len(suite.train)}, got {n_train}")
    if not 1 <= n_test <= len(suite.test):
        raise ValueError(f"--test-domains must be in 1..{len(suite.test)}, got {n_test}")
    rng = np.random.default_rng([suite_seed, seed])
    train = [int(i) for i in rng.choice(len(suite.train), n_train, replace=False)]
    test = [int(i) for i in rng.choice(len(suite.test), n_test, replace=False)]
    return train, test


def redundant_seed(seed: int, split: str, index: int) -> int:
    """Seed of the wall cells of one domain's redundant variables (the same for every N)."""
    code = {"train": 1, "test": 2}[split]
    return int(np.random.SeedSequence([EXPERIMENT_CODE, seed, code, index, 17]).generate_state(1)[0])


def build_domain(
    kind: Kind, layout: GridLayout, n: int, view_size: int, policy_scope: str, wall_seed: int
) -> GridDomain | NoisyGridDomain:
    """One domain with ``n`` added variables of ``kind`` (plain local view for ``n = 0``)."""
    if kind == "redundant":
        rng = np.random.default_rng(wall_seed)
        return GridDomain(
            layout, view_size=view_size, n_redundant=n, redundant_rng=rng, policy_scope=policy_scope
        )
    if kind == "noisy":
        domain = GridDomain(layout, view_size=view_size, n_noise=n, policy_scope=policy_scope)
        return NoisyGridDomain(domain) if n else domain
    raise ValueError(f"unknown kind {kind!r}")


def smdp_learner(
    domain, options, rng: np.random.Generator, config: SMDPConfig
) -> LearningResult:
    """The learner of both experiments: the fast latent-state learner where observations are
    deterministic, the fast observation-keyed one where they carry noise.

    The noise of a run is drawn from a child of the run's generator (``rng.spawn``, which leaves the
    generator's own stream, and so the action-selection uniforms, untouched): every method learning in
    one test domain sees the same action and noise random numbers.
    """
    if domain.observation_table() is not None:
        return smdp_q_learning(domain, options, rng, config)
    (observation_rng,) = rng.spawn(1)
    return smdp_q_learning_observed(domain, options, rng, config, observation_rng=observation_rng)


# -- DOORMAX -----------------------------------------------------------------------------------------


@dataclass
class DoormaxCurve:
    """DOORMAX in one test domain: the (filled) curve and what was measured."""

    curve: np.ndarray
    measured: int
    steps: int
    unlearnable: list[str]


def doormax_curve(
    kind: Kind, layout: GridLayout, n: int, args: AddedVariablesArgs, rng: np.random.Generator, wall_seed: int
) -> DoormaxCurve:
    """Run DOORMAX in one test domain (see "DOORMAX's budget" in the module docstring)."""
    env_kwargs: dict[str, object] = {"layout": layout, "view_size": args.view_size, "max_steps": args.max_steps}
    if kind == "noisy":
        env_kwargs["n_noise"] = n
    else:
        env_kwargs.update(n_redundant=n, redundant_seed=wall_seed)
    domain = GridOODomain(include_redundant=args.doormax_include_redundant, **env_kwargs)
    env_seed = int(rng.integers(2**31))
    agent = DoormaxAgent(domain.description, rng=rng, gamma=args.doormax_gamma, k=args.doormax_k)
    result = run_agent(
        domain,
        agent,
        seed=env_seed,
        max_episodes=args.episodes,
        max_steps=(args.doormax_noisy_steps or None) if kind == "noisy" and n else None,
    )
    returns = np.asarray(result.episode_returns, dtype=np.float64)
    if returns.size == 0:  # cannot happen: the budget is at least one episode cap (checked in the args)
        raise RuntimeError("DOORMAX finished no episode within its step budget")
    curve = np.empty(args.episodes, dtype=np.float64)
    curve[: returns.size] = returns
    curve[returns.size :] = returns[-DOORMAX_FILL_WINDOW:].mean()
    unlearnable = sorted("/".join(key) for key in agent.learner.unlearnable)
    return DoormaxCurve(curve, int(returns.size), int(result.steps), unlearnable)


# -- one seed ----------------------------------------------------------------------------------------


@dataclass
class AddedRun:
    """What one seed produced, for every N (curves averaged over the seed's test domains)."""

    seed: int
    n_values: tuple[int, ...]
    factored: np.ndarray
    """``(N values, episodes)``: factored options after the last training task."""
    training: np.ndarray
    """``(N values, training tasks, training episodes)``: the learning curves in the training domains."""
    baselines: dict[str, np.ndarray]
    """``perfect`` / ``none`` / ``unfactored`` / ``doormax`` -> ``(N values, episodes)``."""
    doormax_measured: np.ndarray
    """``(N values, test domains)``: DOORMAX episodes actually run (the rest of the curve is filled)."""
    doormax_steps: np.ndarray
    """``(N values, test domains)``: DOORMAX environment steps."""
    doormax_unlearnable: list[dict[str, int]]
    """Per N: unlearnable (action/class/attribute) -> in how many test domains."""
    factored_sets: list[list[dict[str, list[str]]]]
    """Per N, per task count: φ per option after grouping."""
    raw_factored_sets: list[list[dict[str, list[str]]]]
    """Per N, per task count: Algorithm 1's φ per option."""
    skipped: list[dict[str, int]]
    """Per N: why options got no factored version after the last task."""
    stuck: list[int]
    """Per N: option executions ended by a stuck rule after the last task, summed over test domains."""
    train_layouts: list[int]
    test_layouts: list[int]
    train_colours: list[tuple[str, str]] = field(default_factory=list)


def _seed_layouts(args: AddedVariablesArgs, seed: int) -> tuple[list[int], list[int], list[GridLayout], list[GridLayout]]:
    suite = sample_suite(args.suite_seed)
    train_idx, test_idx = layout_indices(args.suite_seed, seed, args.train_domains, args.test_domains)
    return train_idx, test_idx, [suite.train[i] for i in train_idx], [suite.test[i] for i in test_idx]


def doormax_n(kind: Kind, args: AddedVariablesArgs, n: int) -> int:
    """The N DOORMAX's OO-MDP sees: redundant variables are invisible to it unless described, so one
    DOORMAX run (N = 0) serves every N of the redundant experiment."""
    return n if (kind == "noisy" or args.doormax_include_redundant) else 0


def units(kind: Kind, args: AddedVariablesArgs) -> list[Unit]:
    """Per seed: the SMDP methods at every N (``smdp``, method ``n<N>``), then DOORMAX at every N it sees."""
    smdp = [Unit("smdp", seed, f"n{n}") for seed in range(args.seeds) for n in args.ns]
    doormax_ns = sorted({doormax_n(kind, args, n) for n in args.ns})
    return smdp + [Unit("doormax", seed, f"n{n}") for seed in range(args.seeds) for n in doormax_ns]


def run_unit(payload: tuple[Kind, AddedVariablesArgs], unit: Unit) -> dict | list[DoormaxCurve]:
    """One unit: the SMDP methods for one (seed, N), or DOORMAX in the seed's test domains at one N."""
    kind, args = payload
    n = int(unit.method[1:])
    if unit.stage == "doormax":
        return doormax_unit(kind, args, unit.seed, n)
    return smdp_unit(kind, args, unit.seed, n)


def smdp_unit(kind: Kind, args: AddedVariablesArgs, seed: int, n: int) -> dict:
    """The training loop with N added variables, then factored and the baselines in the test domains."""
    _, _, train_layouts, test_layouts = _seed_layouts(args, seed)
    rng_for = rng_factory(EXPERIMENT_CODE, seed)
    threshold = None if args.grouping == "none" else GroupThreshold.parse(args.grouping)
    setting = TransferSetting(
        protocol="learned_once",
        config=args.train_config,
        factorer=OptionFactorer(
            random_state=seed, branch=args.branch, min_impurity_decrease=args.min_impurity_decrease
        ),
        threshold=threshold,
    )
    train = [
        build_domain(kind, layout, n, args.view_size, args.policy_scope, redundant_seed(seed, "train", i))
        for i, layout in enumerate(train_layouts)
    ]
    test = [
        build_domain(kind, layout, n, args.view_size, args.policy_scope, redundant_seed(seed, "test", j))
        for j, layout in enumerate(test_layouts)
    ]
    # Training loop of the grouping experiment; the test domains are evaluated after the last task
    # only (the point of Fig. 4.9 / 4.10), with the keys ("test", j) the loop itself would use.
    loop = sequential_transfer(train, [], setting, rng_for, learner=smdp_learner)
    source = list(train[0].options())
    options, skips = apply_factoring(source, loop[-1].factored_sets, "projected")
    curves, stuck = [], 0
    for j, domain in enumerate(test):
        result = smdp_learner(domain, options, rng_for(("test", j)), args.config)
        curves.append(result.episode_rewards)
        stuck += sum(result.stuck_counts().values())
    base = baseline_curves(source, test, args.config, rng_for, learner=smdp_learner)
    return {
        "factored": np.mean(curves, axis=0),
        "training": np.stack([step.train_rewards for step in loop]),
        **{name: base[name].mean(axis=0) for name in ("perfect", "none", "unfactored")},
        "factored_sets": [{k: sorted(v) for k, v in step.factored_sets.items()} for step in loop],
        "raw_factored_sets": [{k: sorted(v) for k, v in step.raw_factored_sets.items()} for step in loop],
        "skipped": dict(Counter(skip.reason.split(":")[0] for skip in skips)),
        "stuck": int(stuck),
    }


def doormax_unit(kind: Kind, args: AddedVariablesArgs, seed: int, n: int) -> list[DoormaxCurve]:
    """DOORMAX in each of the seed's test domains, its OO-MDP describing ``n`` added variables."""
    _, _, _, test_layouts = _seed_layouts(args, seed)
    rng_for = rng_factory(EXPERIMENT_CODE, seed)
    return [
        doormax_curve(kind, layout, n, args, rng_for(("test", j, 1)), redundant_seed(seed, "test", j))
        for j, layout in enumerate(test_layouts)
    ]


def assemble(kind: Kind, args: AddedVariablesArgs, results: Mapping[Unit, object], seed: int) -> AddedRun:
    """One seed's :class:`AddedRun` from its units' results."""
    train_idx, test_idx, train_layouts, _ = _seed_layouts(args, seed)
    parts = [results[Unit("smdp", seed, f"n{n}")] for n in args.ns]
    doormax = [results[Unit("doormax", seed, f"n{doormax_n(kind, args, n)}")] for n in args.ns]
    return AddedRun(
        seed=seed,
        n_values=args.ns,
        factored=np.stack([p["factored"] for p in parts]),
        training=np.stack([p["training"] for p in parts]),
        baselines={
            **{name: np.stack([p[name] for p in parts]) for name in ("perfect", "none", "unfactored")},
            "doormax": np.stack([np.mean([r.curve for r in runs], axis=0) for runs in doormax]),
        },
        doormax_measured=np.array([[r.measured for r in runs] for runs in doormax], dtype=np.int64),
        doormax_steps=np.array([[r.steps for r in runs] for runs in doormax], dtype=np.int64),
        doormax_unlearnable=[dict(Counter(name for r in runs for name in r.unlearnable)) for runs in doormax],
        factored_sets=[p["factored_sets"] for p in parts],
        raw_factored_sets=[p["raw_factored_sets"] for p in parts],
        skipped=[p["skipped"] for p in parts],
        stuck=[p["stuck"] for p in parts],
        train_layouts=train_idx,
        test_layouts=test_idx,
        train_colours=[layout.colours for layout in train_layouts],
    )


# -- reporting ---------------------------------------------------------------------------------------


def _curves(runs: Sequence[AddedRun]) -> dict[str, np.ndarray]:
    """Method -> ``(seeds, N values, episodes)``; factored after the last training task."""
    curves = {"factored": np.stack([r.factored for r in runs])}
    for name in ("perfect", "none", "unfactored", "doormax"):
        curves[name] = np.stack([r.baselines[name] for r in runs])
    return curves


def _falls(series: Mapping[str, Mapping[str, float]], n_first: int, n_last: int) -> dict[str, object]:
    """Whether a method's total reward at the largest N is lower than at the smallest N by more than one
    standard deviation over seeds (the larger of the two), with the numbers behind it."""
    first, last = series[str(n_first)], series[str(n_last)]
    change = last["mean"] - first["mean"]
    spread = max(first["std"], last["std"])
    return {
        "falls": bool(change < -spread),
        f"total_reward_n{n_first}": first["mean"],
        f"total_reward_n{n_last}": last["mean"],
        "change": change,
        "relative_change": change / abs(first["mean"]) if first["mean"] else float("nan"),
        "one_std": spread,
    }


def findings(kind: Kind, total: Mapping[str, Mapping[str, Mapping[str, float]]], ns: Sequence[int]) -> dict:
    """The dissertation's findings for ``kind``, checked against the total rewards (see ``_falls``)."""
    first, last = ns[0], ns[-1]
    trend = {method: _falls(total[method], first, last) for method in METHODS}
    if first == 0 and len(ns) > 2:  # the same test among domains that all have added variables
        for method in METHODS:
            trend[method]["among_n_above_0"] = _falls(total[method], ns[1], last)
    if kind == "redundant":
        best = {
            str(n): max(METHODS, key=lambda m: total[m][str(n)]["mean"]) for n in ns
        }
        result = {
            "doormax_best": {
                "reproduced": all(b == "doormax" for b in best.values()),
                "best_method_per_n": best,
            },
            "factored_flat_as_n_grows": {"reproduced": not trend["factored"]["falls"], **trend["factored"]},
            "unfactored_and_q_learning_fall": {
                "reproduced": trend["unfactored"]["falls"] and trend["none"]["falls"],
                "unfactored": trend["unfactored"],
                "none": trend["none"],
            },
        }
    else:
        result = {
            "factored_holds": {"reproduced": not trend["factored"]["falls"], **trend["factored"]},
            "doormax_unfactored_and_q_learning_fall": {
                "reproduced": all(trend[m]["falls"] for m in ("doormax", "unfactored", "none")),
                **{m: trend[m] for m in ("doormax", "unfactored", "none")},
            },
        }
    result["criterion"] = (
        f"'falls': mean total reward at N={last} below N={first} by more than one std over seeds "
        "(the larger of the two); 'flat' / 'holds': does not fall; 'among_n_above_0' applies the same test "
        "from the smallest N > 0"
    )
    result["trend_per_method"] = trend
    return result


def _consensus(per_seed: Sequence[Mapping[str, Sequence[str]]]) -> dict[str, dict[str, object]]:
    counts: dict[str, Counter[tuple[str, ...]]] = {}
    for sets in per_seed:
        for option, phi in sets.items():
            counts.setdefault(option, Counter())[tuple(phi)] += 1
    out = {}
    for option in sorted(counts):
        phi, agree = counts[option].most_common(1)[0]
        out[option] = {"most_common": list(phi), "seeds": agree, "of": sum(counts[option].values())}
    return out


def _added_share(runs: Sequence[AddedRun], i: int, prefix: str, raw: bool) -> dict[str, float]:
    """Over (seed, option) after the last task: how often φ holds an added variable, and how many."""
    holds, counts = [], []
    for run in runs:
        sets = (run.raw_factored_sets if raw else run.factored_sets)[i][-1]
        for phi in sets.values():
            added = [v for v in phi if v.startswith(prefix) and v[len(prefix) :].isdigit()]
            holds.append(bool(added))
            counts.append(len(added))
    return {
        "fraction_of_phi_with_added": float(np.mean(holds)) if holds else float("nan"),
        "mean_added_in_phi": float(np.mean(counts)) if counts else float("nan"),
        "cases": len(holds),
    }


def summarise_runs(kind: Kind, args: AddedVariablesArgs, runs: Sequence[AddedRun]) -> dict:
    """The ``summary.json`` document (see the module docstring)."""
    ns = args.ns
    n_max = args.train_domains
    curves = _curves(runs)
    none = curves["none"]
    methods: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
    for method in METHODS:
        methods[method] = {
            str(n): curve_summary(curves[method][:, i], none[:, i], args.threshold) for i, n in enumerate(ns)
        }
    total = {m: {n: per_n[n]["total_reward"] for n in per_n} for m, per_n in methods.items()}
    training = np.stack([r.training for r in runs])  # (seeds, N, tasks, training episodes)
    per_task = {
        str(n): {
            str(t + 1): {"mean": float(training[:, i, t].sum(axis=-1).mean()), "std": float(training[:, i, t].sum(axis=-1).std())}
            for t in range(n_max)
        }
        for i, n in enumerate(ns)
    }
    prefix = "wallDist" if kind == "redundant" else "noise"
    measured = np.stack([r.doormax_measured for r in runs])  # (seeds, N, test domains)
    doormax_steps = np.stack([r.doormax_steps for r in runs])
    unlearnable: dict[str, dict[str, int]] = {}
    for i, n in enumerate(ns):
        merged: Counter[str] = Counter()
        for run in runs:
            merged.update(run.doormax_unlearnable[i])
        unlearnable[str(n)] = dict(sorted(merged.items()))
    reused = kind == "redundant" and not args.doormax_include_redundant
    return {
        "experiment": f"grid {kind}",
        "dissertation": "section 4.5, " + ("Fig. 4.9" if kind == "redundant" else "Fig. 4.10") + ", Appendix C",
        "args": config_of(args),
        "seeds": [r.seed for r in runs],
        "n_values": list(ns),
        "n_tasks": n_max,
        "added_variables": f"{prefix}1..N",
        "total_reward": total,
        "total_reward_readme": (
            "area under the learning curve (sum of episode rewards over all episodes), mean and std over "
            f"seeds; each seed's curve is the mean over its {args.test_domains} test domains; factored = "
            f"after {n_max} training tasks"
        ),
        "methods": methods,
        "training_domain_total_reward_per_task": per_task,
        "factored_sets": {str(n): _consensus([r.factored_sets[i][-1] for r in runs]) for i, n in enumerate(ns)},
        "added_variables_in_phi": {
            str(n): {
                "algorithm_1": _added_share(runs, i, prefix, raw=True),
                "after_grouping": _added_share(runs, i, prefix, raw=False),
            }
            for i, n in enumerate(ns)
        },
        "skipped_test_options": {
            str(n): dict(sum((Counter(r.skipped[i]) for r in runs), Counter())) for i, n in enumerate(ns)
        },
        "stuck_executions_per_seed": {str(n): float(np.mean([r.stuck[i] for r in runs])) for i, n in enumerate(ns)},
        "doormax": {
            "max_steps_per_noisy_test_domain": args.doormax_noisy_steps or None,
            "measured_episodes": {
                str(n): {
                    "mean": float(measured[:, i].mean()),
                    "min": int(measured[:, i].min()),
                    "max": int(measured[:, i].max()),
                }
                for i, n in enumerate(ns)
            },
            "curve_filled": bool((measured < args.episodes).any()),
            "fill_rule": f"mean return of the last {DOORMAX_FILL_WINDOW} measured episodes",
            "mean_steps_per_test_domain": {str(n): float(doormax_steps[:, i].mean()) for i, n in enumerate(ns)},
            "run_once_for_every_n": reused,
            "unlearnable_test_domains": unlearnable,
        },
        "findings": findings(kind, total, ns),
    }


def _plots(kind: Kind, args: AddedVariablesArgs, runs: Sequence[AddedRun], summary: dict, out) -> list:
    ns = args.ns
    what = "redundant" if kind == "redundant" else "noisy"
    figure_no = "4.9" if kind == "redundant" else "4.10"
    total = summary["total_reward"]
    series = {
        LABELS[m]: ([total[m][str(n)]["mean"] for n in ns], [total[m][str(n)]["std"] for n in ns])
        for m in METHODS
    }
    figures = [
        plot_metric_versus(
            list(ns),
            series,
            out / "total_reward_vs_n.png",
            f"total reward vs {what} variables (Fig. {figure_no}; {len(runs)} seeds, ±1 std)",
            f"number of {what} variables N",
            "total reward (area under the curve)",
        )
    ]
    curves = _curves(runs)
    measured = np.stack([r.doormax_measured for r in runs])
    for i, n in enumerate(ns):
        shown = int(measured[:, i].min())
        doormax_label = LABELS["doormax"]
        if shown < args.episodes:
            doormax_label += f": {shown}+ episode{'s' * (shown > 1)} run, rest filled (dashed)"
        labelled = {
            f"{LABELS['factored']} ({args.train_domains} tasks)": curves["factored"][:, i],
            LABELS["perfect"]: curves["perfect"][:, i],
            LABELS["none"]: curves["none"][:, i],
            LABELS["unfactored"]: curves["unfactored"][:, i],
            doormax_label: curves["doormax"][:, i],
        }
        styles = {
            **PLOT_STYLES,
            f"{LABELS['factored']} ({args.train_domains} tasks)": PLOT_STYLES["factored options"],
            doormax_label: {
                **PLOT_STYLES["DOORMAX (OO-MDP)"],
                **({"linestyle": "--"} if shown < args.episodes else {}),
            },
        }
        figures.append(
            plot_learning_curves(
                labelled,
                out / f"learning_curves_n{n}.png",
                f"grid {kind}, N = {n} {what} variables ({len(runs)} seeds)",
                styles=styles,
            )
        )
    return figures


def _print_table(total: Mapping[str, Mapping[str, Mapping[str, float]]], ns: Sequence[int]) -> None:
    print(f"{'method':<22}" + "".join(f"{'N=' + str(n):>22}" for n in ns))
    for method in METHODS:
        cells = [
            f"{total[method][str(n)]['mean']:>12.0f} ±{total[method][str(n)]['std']:<8.0f}" for n in ns
        ]
        print(f"{LABELS[method]:<22}" + "".join(cells))


def main_for(kind: Kind, argv: Sequence[str], presets: Mapping[str, Mapping[str, object]]) -> int:
    """The whole experiment for ``kind``: parse, run every unit, write and print the outputs."""
    args, execution = parse_args(AddedVariablesArgs, argv, f"factored-skills grid {kind}", presets)
    layout_indices(args.suite_seed, 0, args.train_domains, args.test_domains)  # bad sizes fail here
    with Sweep(f"grid {kind}", args, execution, units(kind, args)) as sweep:
        results = sweep.run(run_unit, (kind, args), units(kind, args), f"grid {kind}")
    return report_for(kind, args, results, sweep.out)


def report_for(kind: Kind, args: AddedVariablesArgs, results: Mapping[Unit, object], out: Path) -> int:
    """Write the outputs (module docstring) from the units' results, and print the findings."""
    runs = [assemble(kind, args, results, seed) for seed in range(args.seeds)]
    ns = args.ns
    curves = _curves(runs)
    write_npz(
        out / "curves.npz",
        {
            **curves,
            "training": np.stack([r.training for r in runs]),
            "doormax_measured_episodes": np.stack([r.doormax_measured for r in runs]),
            "n_values": np.array(ns),
            "seeds": np.array([r.seed for r in runs]),
            "curves_readme": np.array(
                "factored (after the last training task), perfect, none, unfactored, doormax: (seeds, N values, "
                "episodes), each averaged over the seed's test domains; training: (seeds, N values, training "
                "tasks, training episodes), the curves in the training domains; doormax_measured_episodes: (seeds, N values, test domains), the "
                "DOORMAX episodes actually run (later episodes of its curve are filled, see summary.json)"
            ),
        },
    )
    summary = summarise_runs(kind, args, runs)
    write_json(out / "summary.json", summary)
    write_json(
        out / "factored_sets.json",
        {
            str(run.seed): {
                "train_layouts": run.train_layouts,
                "test_layouts": run.test_layouts,
                "train_colours": run.train_colours,
                **{
                    f"N={n}": {
                        "after_tasks": {str(t + 1): s for t, s in enumerate(run.factored_sets[i])},
                        "algorithm_1_before_grouping": {
                            str(t + 1): s for t, s in enumerate(run.raw_factored_sets[i])
                        },
                    }
                    for i, n in enumerate(ns)
                },
            }
            for run in runs
        },
    )
    figures = _plots(kind, args, runs, summary, out)

    print(
        f"grid {kind}: {args.seeds} seeds x N in {list(ns)}, {args.train_domains} training x "
        f"{args.test_domains} test domains, {args.view_size}x{args.view_size} view, {args.episodes} episodes "
        f"of at most {args.max_steps} steps"
    )
    print("\ntotal reward (area under the curve), mean ± std over seeds:")
    _print_table(summary["total_reward"], ns)
    first = runs[0]
    for i, n in enumerate(ns):
        print(f"\nN = {n}: phi after {args.train_domains} task(s), seed 0 (Algorithm 1 -> after grouping):")
        compact = ("v", "wallDist", "noise")
        raw, grouped = first.raw_factored_sets[i][-1], first.factored_sets[i][-1]
        for option in sorted(grouped):
            print(f"  phi({option}) = {format_phi(raw[option], compact)} -> {format_phi(grouped[option], compact)}")
    dm = summary["doormax"]["measured_episodes"]
    print("\nDOORMAX episodes run per test domain (rest of the curve filled): " + ", ".join(
        f"N={n}: {dm[str(n)]['min']}..{dm[str(n)]['max']}" for n in ns
    ))
    print("\nfindings:")
    for name, value in summary["findings"].items():
        if name != "trend_per_method":
            print(f"  {name}: {value}")
    print("\nwrote:")
    for path in [out / "summary.json", out / "curves.npz", out / "factored_sets.json", *figures]:
        print(f"  {path}")
    return 0
