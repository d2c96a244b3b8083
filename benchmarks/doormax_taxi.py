"""DOORMAX on gymnasium's Taxi: steps to the optimal policy, mean over 20 seeds.

What is measured ("steps to the optimal policy"), precisely:

* The agent is DOORMAX (``factoring.doormax``) with the Taxi OO-MDP of ``factored_skills.adapters.taxi``,
  gamma = 0.95, k = 3, R_max = 20. It learns transitions *and* rewards/termination from scratch (Diuk's
  dissertation gives its DOORMAX the reward function; we do not).
* It runs for ``--steps`` environment steps (default 3000) of episodes from the env's random starts:
  ``reset(seed=seed)`` for the first episode, plain ``reset()`` after each termination or the 200-step
  truncation, so the env's own random stream continues; agent ties are broken by
  ``numpy.random.default_rng(seed)``.
* After every step in which the model changed (the greedy policy can change only then), we plan on the
  learned model over all 400 non-terminal Taxi states and compare with the true MDP: the optimal action
  values Q* come from value iteration on ``env.unwrapped.P`` (gamma = 0.95, to 1e-12). The policy counts
  as optimal when, in *every* non-terminal state, *every* action the agent rates best (within 1e-7 of
  its maximum — it breaks such ties at random) has Q* within 1e-6 of the optimal value. Comparing values
  with a tolerance, not action indices, is needed because many Taxi states have several optimal actions.
* The figure for a seed is the number of steps after which the policy is optimal and stays optimal to
  the end of the run. A seed whose policy is not optimal at the end counts as ``--steps`` (and is
  reported); the script also reports whether the policy ever stopped being optimal after first being so.

This is stricter than Diuk's protocol (optimal from six probe start states, not all 400 states) and uses
gymnasium's Taxi, where a drop-off at any depot releases the passenger (see ``factored_skills.adapters.taxi``).
For reference: Diuk's dissertation reports 529 steps; the issue quotes 498 for a public reimplementation
(Borea 2020, whose code changes the env so drop-offs work only at the destination, and which learns
rewards too). Target: <= 800.

Prints one line per seed, a summary, and the JSON last line ``{"doormax_taxi_steps": mean, ...}``.
"""

from __future__ import annotations

import json
import statistics
import time

from bench_options import parse_options

from factored_skills.adapters.taxi import TaxiOODomain, learn_taxi, taxi_env_id

OPTIONS = {
    "seeds": (20, "number of seeds (0..seeds-1)"),
    "steps": (3000, "environment steps per seed"),
    "k": (3, "DOORMAX's maximum effects per effect type"),
}
"""The command line: ``--name`` per entry, ``(default, help)`` (:mod:`bench_options`)."""

GAMMA = 0.95


def main() -> None:
    args = parse_options(__doc__, OPTIONS)

    domain = TaxiOODomain()
    q_star = domain.optimal_q(GAMMA)
    print(f"env {taxi_env_id()}, gamma {GAMMA}, k {args.k}, {args.steps} steps per seed")
    figures, unheld, never, seconds = [], 0, 0, []
    for seed in range(args.seeds):
        start = time.perf_counter()
        result = learn_taxi(seed, max_steps=args.steps, gamma=GAMMA, k=args.k, domain=domain, q_star=q_star)
        seconds.append(time.perf_counter() - start)
        steps = result.steps_to_optimal if result.steps_to_optimal is not None else args.steps
        never += result.steps_to_optimal is None
        unheld += result.times_unheld > 0
        figures.append(steps)
        print(
            f"seed {seed:2d}: optimal after {steps:5d} steps (first optimal at {result.first_optimal}, "
            f"un-held {result.times_unheld}x), {result.episodes} episodes, {result.plans} plans, "
            f"unlearnable {len(result.unlearnable)}, {seconds[-1]:.2f} s"
        )
    mean = statistics.fmean(figures)
    std = statistics.pstdev(figures)
    print(
        f"mean {mean:.1f} +- {std:.1f} (std), median {statistics.median(figures)}, "
        f"min {min(figures)}, max {max(figures)}; seeds never optimal: {never}; "
        f"seeds that un-held: {unheld}; {statistics.fmean(seconds):.2f} s per seed"
    )
    print(
        json.dumps(
            {
                "doormax_taxi_steps": round(mean, 1),
                "std": round(std, 1),
                "median": statistics.median(figures),
                "min": min(figures),
                "max": max(figures),
                "seeds": args.seeds,
                "steps_per_seed": args.steps,
                "seeds_never_optimal": never,
                "seeds_unheld": unheld,
                "seconds_per_seed": round(statistics.fmean(seconds), 2),
                "target": 800,
            }
        )
    )


if __name__ == "__main__":
    main()
