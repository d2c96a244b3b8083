"""Baselines from outside the factoring framework: a standard deep-RL agent (PPO) beside the factored options.

:mod:`~factored_skills.baselines.ppo` trains Stable-Baselines3's PPO (the optional ``[deep]`` extra),
:mod:`~factored_skills.baselines.tabular` reruns the factored options and primitive Q-learning in the same
held-out layouts with their step counts, :mod:`~factored_skills.baselines.metrics` scores every learning
run at equal environment steps, and :mod:`~factored_skills.baselines.ppo_table` is the command
(``factored-skills kitchen ppo`` / ``grid ppo``) that writes the table.
"""
