"""The dissertation's experiments as CLI commands (`factored-skills grid ...`, `factored-skills kitchen ...`).

The framework shared by both suites sits at this level: the argument blocks (:mod:`.args`), the experiment
spec and its sweep glue (:mod:`.spec`, :mod:`.sweep`, :mod:`.command_line`), outputs (:mod:`.outputs`), the
method tables and labels (:mod:`.method_tables`), the learned φ against its controls (:mod:`.phi_controls`)
and against the truth (:mod:`.phi_recovery`). Each suite's experiments are in :mod:`.grid` and
:mod:`.kitchen`; an experiment module reads top to bottom: its arguments, its units, its findings and its
report.
"""
