"""Adapters from environments written elsewhere to the core's protocols.

:mod:`.taxi` shows gymnasium's Taxi to DOORMAX as an OO-MDP. It lives here, in the composition root,
because it imports gymnasium, which the env-agnostic core (:mod:`factoring`) must not.
"""
