"""The kitchen suite's experiments: a task's skills transferred to held-out kitchens (§4.6) and carried
across tasks, with their settings, training and test stages, layouts, rollout and report. Nothing here
imports the grid suite."""
