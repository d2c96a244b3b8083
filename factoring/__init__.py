"""The env-agnostic core: options, SMDP Q-learning, tree models, Algorithm 1 and 2, transfer, metrics.

It imports no environment package; environments reach it through the domain protocol. Modules, in the
order of the method (dissertation §3):

- :mod:`~factoring.domain` — the :class:`~factoring.domain.Domain` protocol, integer transition tables;
- :mod:`~factoring.options` — options, factored options ``(I*, π*, β*, φ)``, projection and mapping by name;
- :mod:`~factoring.shortest_paths` — optimal options from NetworkX shortest paths;
- :mod:`~factoring.stops` — why an option execution stops: the rule and its enum, shared with the kernels;
- :mod:`~factoring.execution` — where options are available and their precomputed outcomes;
- :mod:`~factoring.smdp` — SMDP Q-learning (fast learner + plain-Python reference), logging ``(s, o, s')``;
  :mod:`~factoring.smdp_observed` — the same keyed by noisy observations; both run the compiled loop of
  :mod:`~factoring.episode_loop`;
- :mod:`~factoring.rollout` — a learned agent's greedy policy, replayed step by step;
- :mod:`~factoring.trajectories` — logs joined by variable name, change indicators, model inputs;
- :mod:`~factoring.models`, :mod:`~factoring.factorer` — per-variable trees, Algorithm 1, ``OptionFactorer``;
- :mod:`~factoring.grouping` — Algorithm 2; :mod:`~factoring.refinement` — §3.2;
- :mod:`~factoring.transfer` — the transfer protocols and baselines; :mod:`~factoring.metrics`,
  :mod:`~factoring.plots` — Taylor & Stone's metrics and the figures.
- :mod:`~factoring.ground_truth` — each option's true effects and preconditions, from the domain's tables;
  :mod:`~factoring.phi_scores` — φ scored against them, and the oracle-φ / random-φ ablations.

Submodules are imported on demand (importing :mod:`factoring` alone loads none of numba, scikit-learn or
matplotlib).
"""
