"""DOORMAX on the grid suite through its OO-MDP description (minigrid_like.oomdp, dissertation Table 4.1)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import minigrid_like  # noqa: F401  (registers the gymnasium ids)
from factoring.doormax import DoormaxAgent, DoormaxLearner, OOMDPDescription, Term, run_agent
from minigrid_like.core import KeyDoorWorld
from minigrid_like.oomdp import GridOODomain, grid_description, grid_oo_state, latent_state
from scenes.grid_layout import DIRECTION_NAMES
from scenes.grid_rules import FORWARD, PICK_UP, USE
from scenes.grid_sampler import suite_layout

SIDE = {"east": "E", "south": "S", "west": "W", "north": "N"}


@pytest.fixture(scope="module")
def world() -> KeyDoorWorld:
    return KeyDoorWorld(suite_layout(0, "train", 0))


def _bit(desc, bits, name, class_name=None):
    names = [t.name for t in (desc.condition_terms(class_name) if class_name else desc.global_terms)]
    return bool(bits >> names.index(name) & 1)


def test_the_conditions_say_exactly_when_actions_do_something(world):
    """Over every reachable state: forward is blocked iff the agent touches a wall, a key on the floor
    or a locked door on the side it faces; pick up / use change a key / door iff the per-object
    conditions say so."""
    desc = grid_description(world.layout.width, world.layout.height)
    for latent in world.states:
        if world.is_terminal(latent):
            continue
        state = grid_oo_state(world.layout, latent)
        assert latent_state(state) == latent
        g = desc.global_condition(state)
        side = SIDE[DIRECTION_NAMES[latent[2]]]
        blocked = any(_bit(desc, g, f"touching{side}(agent, {k})") for k in ("wall", "key", "lockedDoor"))
        assert blocked == (world.step(latent, FORWARD)[0] == latent)
        picks = any(
            _bit(desc, c, "facing(agent, key)", "Key") and not _bit(desc, c, "key.collected", "Key")
            for c in (desc.object_condition(state, k, g) for k in state.of_class("Key"))
        )
        assert picks == (world.step(latent, PICK_UP)[0] != latent)
        opens = any(
            _bit(desc, c, "facing(agent, door)", "Door")
            and _bit(desc, c, "holdsKey(agent, door)", "Door")
            and not _bit(desc, c, "door.opened", "Door")
            for c in (desc.object_condition(state, d, g) for d in state.of_class("Door"))
        )
        assert opens == (world.step(latent, USE)[0] != latent)


def test_doormax_learns_a_grid_domain_and_then_walks_the_shortest_path(world):
    domain = GridOODomain(layout=world.layout, max_steps=1000)
    agent = DoormaxAgent(domain.description, rng=np.random.default_rng(0))
    result = run_agent(domain, agent, seed=0, max_episodes=8)
    shortest = int(world.steps_to_goal[world.initial_index])
    assert result.episode_lengths[-2:] == [shortest, shortest]
    assert agent.learner.unlearnable == {} and agent.learner.unlearnable_outcomes == {}
    learner = agent.learner
    east = next(e for e in learner.effects("forward", "Agent", "x") if e.effect == 1)
    assert east.effect_type == "arithmetic"
    assert east.condition["direction=east"] is True and east.condition["touchingE(agent, wall)"] is False
    pickup = {e.effect_type: e for e in learner.effects("pick up", "Key", "collected")}["assignment"]
    assert pickup.effect == 1
    assert pickup.condition["facing(agent, key)"] is True and pickup.condition["key.collected"] is False
    use = {e.effect_type: e for e in learner.effects("use", "Door", "opened")}["assignment"]
    assert (use.condition["facing(agent, door)"], use.condition["holdsKey(agent, door)"]) == (True, True)
    assert use.condition["door.opened"] is False
    goal = learner.outcomes("forward", no_change=False)[(100.0, True)]
    assert goal["next on(agent, goal)"] is True


def test_noisy_variables_make_doormax_fail_without_crashing():
    domain = GridOODomain(gym.make("FactoredSkills/KeyDoorNoisy-v0"))
    assert domain.n_noise == 5
    agent = DoormaxAgent(domain.description, rng=np.random.default_rng(0))
    result = run_agent(domain, agent, seed=0, max_steps=300)
    assert result.steps == 300
    unlearnable = agent.learner.unlearnable
    noisy_actions = {key[0] for key in unlearnable if key[1:] == ("Sensor", "value")}
    assert noisy_actions == set(domain.description.actions)
    # the noise-free parts are untouched; the agent's own moves are still learned
    assert ("forward", "Agent", "x") not in unlearnable


def test_redundant_variables_are_left_out_unless_asked_for():
    plain = GridOODomain(view_size=5, n_redundant=4)
    assert not plain.reset(seed=0).of_class("WallDistance")
    with_them = GridOODomain(view_size=5, n_redundant=4, include_redundant=True)
    state = with_them.reset(seed=0)
    distances = state.of_class("WallDistance")
    assert len(distances) == 4
    x, y, _ = state.object("agent").values
    for obj in distances:
        wx, wy, value = obj.values
        assert value == abs(wx - x) + abs(wy - y)
    learner = DoormaxLearner(with_them.description)
    for i in range(40):  # walking changes distances by +1 or -1 depending on the side: unlearnable
        a = FORWARD if i % 3 else 1
        nxt, r, term, trunc = with_them.step(a)
        learner.observe(state, a, nxt, r, term)
        state = nxt
    assert ("forward", "WallDistance", "value") in learner.unlearnable


def test_declared_reads_give_the_same_conditions_and_skip_the_sensors():
    """Conditions cached on the objects the terms read equal the ones computed from the whole state,
    and a new sensor reading costs no new term evaluation."""
    domain = GridOODomain(view_size=5, n_noise=3)
    desc = domain.description
    calls = []

    def counted(term):
        def holds(*args):
            calls.append(term.name)
            return term.holds(*args)

        return holds

    blind = OOMDPDescription(
        classes=desc.classes,
        terms=tuple(Term(t.name, counted(t), t.target_class) for t in desc.terms),  # no reads declared
        actions=desc.actions,
        reward_max=desc.reward_max,
    )
    assert desc.read_classes is not None and "Sensor" not in desc.read_classes
    assert blind.read_classes is None
    with_reads, without = DoormaxLearner(desc), DoormaxLearner(blind)
    state = domain.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(200):
        assert with_reads.conditions(state) == without.conditions(state)
        state, _, terminated, _ = domain.step(int(rng.integers(5)))
        if terminated:
            state = domain.reset()
    fresh = state.replace({6: (123.0,)})  # the first sensor (after agent, 2 keys, 2 doors, goal)
    assert fresh.objects[6].cls.name == "Sensor"
    counting = DoormaxLearner(
        OOMDPDescription(
            classes=desc.classes,
            terms=tuple(Term(t.name, counted(t), t.target_class, t.reads) for t in desc.terms),
            actions=desc.actions,
            reward_max=desc.reward_max,
        )
    )
    counting.conditions(state)
    calls.clear()
    assert counting.conditions(fresh) == counting.conditions(state)
    assert calls == []


def test_the_adapter_rejects_what_it_cannot_describe():
    with pytest.raises(ValueError, match="either an env"):
        GridOODomain(gym.make("FactoredSkills/KeyDoor-v0"), view_size=5)
    with pytest.raises(TypeError, match="KeyDoorEnv"):
        GridOODomain(gym.make("CartPole-v1"))


def test_noisy_variables_are_sensors_unless_left_out():
    given = GridOODomain(view_size=5, n_noise=3)
    assert len(given.reset(seed=0).of_class("Sensor")) == 3
    left_out = GridOODomain(view_size=5, n_noise=3, include_noise=False)
    state = left_out.reset(seed=0)
    assert not state.of_class("Sensor")
    plain = GridOODomain(view_size=5)  # the same objects as without noise at all
    assert state == plain.reset(seed=0)
