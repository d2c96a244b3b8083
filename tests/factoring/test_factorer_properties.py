"""Property tests of :class:`OptionFactorer`: what φ must not depend on (issue 7).

Two families of logs:

- *arbitrary* logs (noisy changes, small samples, CART ties everywhere) for the properties that hold
  for every log: the order of variables, options and rows cannot matter, because logs are joined into
  canonical (sorted-by-name) column order and CART's counts do not depend on row order;
- *clean* logs for the properties that only hold when neither CART's tie-breaking nor chance can decide
  φ. CART breaks exact ties between equally good splits by its random feature order, and that order
  depends on the number and position of the columns, so renaming variables (which moves columns) or
  adding a varying variable (which adds one) may flip a tie and with it φ; on a few dozen rows a random
  added column can also be a genuinely better split by chance. The clean logs rule both out (see
  :func:`clean_logs`). On arbitrary logs these properties do fail: of 300 logs, renaming changed φ of
  116, all through ties (φ of the same log also changed with ``random_state``); a random never-changing
  added variable changed φ of 332 of 600 fits, 299 through ties and the rest on logs of <= 57 rows.
  These are CART's behaviour, not bugs of the factorer.

``tests/factoring/test_factorer.py`` already checks permuted variables plus constant extra variables on
arbitrary logs; this file adds option order, row order, renaming, and varying unrelated variables.
"""

from __future__ import annotations

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from factoring.factorer import OptionFactorer
from factoring.trajectories import Trajectories

PRUNED = 0.02  # the experiments' --min-impurity-decrease
PROPERTY = settings(max_examples=100, deadline=None, derandomize=True)

LOWER = "abcdefghijklmnopqrstuvwxyz"
variable_names = st.text(alphabet=LOWER, min_size=1, max_size=3)
option_names = st.text(alphabet=LOWER.upper(), min_size=1, max_size=3)  # never clash with variables


def fit(log: Trajectories | list[Trajectories], **params) -> dict[str, frozenset[str]]:
    return OptionFactorer(**params).fit(log).factored_sets_


tree_params = st.fixed_dictionaries(
    {
        "random_state": st.integers(0, 50),
        "min_impurity_decrease": st.sampled_from([0.0, PRUNED]),
        "branch": st.sampled_from(["any", "executed"]),
        "single_leaf": st.sampled_from(["none", "all"]),
    }
)


# ----------------------------------------------------------------------------- arbitrary logs


@st.composite
def arbitrary_logs(draw) -> Trajectories:
    """Small noisy logs: changes depend on the option, on a state value, and on chance."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    m = draw(st.integers(2, 60))
    v = draw(st.integers(1, 5))
    n_options = draw(st.integers(1, 4))
    start = rng.integers(0, 3, (m, v)).astype(float)
    option = rng.integers(0, n_options, m)
    flip = (rng.random((m, v)) < 0.3) | ((option[:, None] == np.arange(v) % n_options) & (start == 0))
    end = np.where(flip, start + 1, start)
    names = draw(st.lists(variable_names, min_size=v, max_size=v, unique=True))
    options = draw(st.lists(option_names, min_size=n_options, max_size=n_options, unique=True))
    return Trajectories(tuple(names), tuple(options), start, option, end)


@PROPERTY
@given(arbitrary_logs(), tree_params, st.data())
def test_listing_order_of_variables_and_options_never_changes_a_factored_set(log, params, data):
    """Permuting variables (names with their columns) and options (names with their indices) leaves φ
    exactly as it was, for every log, ties included."""
    columns = data.draw(st.permutations(range(len(log.variable_names))))
    order = data.draw(st.permutations(range(len(log.option_names))))
    new_index = np.argsort(order)  # old option index -> position in the permuted option list
    permuted = Trajectories(
        tuple(log.variable_names[i] for i in columns),
        tuple(log.option_names[i] for i in order),
        log.start[:, columns],
        new_index[log.option],
        log.end[:, columns],
    )
    assert fit(permuted, **params) == fit(log, **params)


@PROPERTY
@given(arbitrary_logs(), tree_params, st.data())
def test_row_order_and_splitting_a_log_into_parts_never_change_a_factored_set(log, params, data):
    """Shuffling the option executions, or handing them over as several logs, leaves φ exactly as it was."""
    m = len(log)
    rows = np.array(data.draw(st.permutations(range(m))), dtype=np.int64)
    cuts = sorted(data.draw(st.sets(st.integers(1, m - 1), max_size=3))) if m > 1 else []
    parts = [
        Trajectories(log.variable_names, log.option_names, log.start[idx], log.option[idx], log.end[idx])
        for idx in np.split(rows, cuts)
    ]
    assert fit(parts, **params) == fit(log, **params)


# --------------------------------------------------------------------------------- clean logs

KINDS = ("owned", "conditional", "always", "static")


@st.composite
def clean_logs(draw) -> tuple[Trajectories, dict[str, set[str]], set[str]]:
    """A log in which φ is known and no CART tie can change it; returns (log, true φ, always-changing).

    Conditions, each needed (the counterexample each one prevents in brackets):

    - options are chosen uniformly, independently of the state, and there are at least 3 of them
      [with 2 options the two one-hot columns are complements, equally good splits, and only the one
      CART picks is credited];
    - every variable is changed by exactly one option ("owned": always, "conditional": only while it is
      0, then set to 1), by every option ("always"), or by none ("static": random start values that
      nothing changes) [a variable changed by two of four equally frequent options can be split off
      either by one of its options or by one of the others, equally well, with different φ];
    - conditional variables are binary, and the log has >= 400 rows with every option run from both of
      their values [so the conditioning split and the option split stay far above the pruning threshold
      and no random state column separates the rows an option ran in].
    """
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_options = draw(st.integers(3, 5))
    specs = draw(
        st.lists(
            st.tuples(st.sampled_from(KINDS), st.integers(0, n_options - 1), st.integers(2, 3)),
            min_size=1,
            max_size=5,
        )
    )
    m = draw(st.integers(400, 600))
    names = draw(st.lists(variable_names, min_size=len(specs), max_size=len(specs), unique=True))
    options = draw(st.lists(option_names, min_size=n_options, max_size=n_options, unique=True))
    option = rng.integers(0, n_options, m)
    levels = [2 if kind == "conditional" else k for kind, _, k in specs]
    start = np.column_stack([rng.integers(0, k, m) for k in levels]).astype(float)
    end = start.copy()
    truth: dict[str, set[str]] = {name: set() for name in options}
    always = set()
    for j, (kind, owner, _) in enumerate(specs):
        if kind == "owned":
            rows = option == owner
            end[rows, j] = (start[rows, j] + 1) % levels[j]
        elif kind == "conditional":
            rows = (option == owner) & (start[:, j] == 0)
            end[rows, j] = 1
            for value in (0, 1):  # every option ran from both values
                assume(set(option[start[:, j] == value]) == set(range(n_options)))
        elif kind == "always":
            end[:, j] = (start[:, j] + 1) % levels[j]
            always.add(names[j])
        if kind in ("owned", "conditional"):
            truth[options[owner]].add(names[j])
    return Trajectories(tuple(names), tuple(options), start, option, end), truth, always


def expected(truth: dict[str, set[str]], always: set[str], single_leaf: str) -> dict[str, frozenset[str]]:
    """True φ; with ``single_leaf='all'`` an always-changing variable joins every option's."""
    extra = always if single_leaf == "all" else set()
    return {name: frozenset(found | extra) for name, found in truth.items()}


@PROPERTY
@given(clean_logs(), tree_params, st.data())
def test_renaming_variables_and_options_only_renames_the_factored_sets(case, params, data):
    """On clean logs, renaming variables and options (which reorders the columns CART sees) gives the
    same φ up to the renaming, and that φ is the true one."""
    log, truth, always = case
    new_variables = data.draw(
        st.lists(
            variable_names, min_size=len(log.variable_names), max_size=len(log.variable_names), unique=True
        )
    )
    new_options = data.draw(
        st.lists(option_names, min_size=len(log.option_names), max_size=len(log.option_names), unique=True)
    )
    var_map = dict(zip(log.variable_names, new_variables, strict=True))
    opt_map = dict(zip(log.option_names, new_options, strict=True))
    renamed = Trajectories(tuple(new_variables), tuple(new_options), log.start, log.option, log.end)

    original = fit(log, **params)
    assert original == expected(truth, always, params["single_leaf"])
    mapped = {opt_map[o]: frozenset(var_map[v] for v in phi) for o, phi in original.items()}
    assert fit(renamed, **params) == mapped


@st.composite
def unrelated_variables(draw, m: int):
    """Columns ``(kind, start, end)`` of variables unrelated to the options: constant, random but never
    changing, always changing, or changing with a fixed probability independently of everything."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    columns = []
    for kind in draw(
        st.lists(st.sampled_from(["constant", "static", "always", "random"]), min_size=1, max_size=3)
    ):
        start = rng.integers(0, 6, m).astype(float) if kind != "constant" else np.full(m, 4.0)
        if kind == "always":
            end = start + 1
        elif kind == "random":
            end = start + (rng.random(m) < draw(st.floats(0.1, 0.9)))
        else:
            end = start.copy()
        columns.append((kind, start, end))
    return columns


def with_unrelated(log: Trajectories, columns, names, positions) -> Trajectories:
    variables, start, end = list(log.variable_names), log.start, log.end
    for (_, s, e), name, position in zip(columns, names, positions, strict=True):
        position = min(position, len(variables))
        variables.insert(position, name)
        start = np.insert(start, position, s, axis=1)
        end = np.insert(end, position, e, axis=1)
    return Trajectories(tuple(variables), log.option_names, start, log.option, end)


def draw_unrelated(data, log: Trajectories):
    columns = data.draw(unrelated_variables(len(log)))
    taken = set(log.variable_names)
    names = data.draw(
        st.lists(
            variable_names.filter(lambda n: n not in taken),
            min_size=len(columns),
            max_size=len(columns),
            unique=True,
        )
    )
    positions = data.draw(st.lists(st.integers(0, 8), min_size=len(columns), max_size=len(columns)))
    return columns, names, with_unrelated(log, columns, names, positions)


@PROPERTY
@given(clean_logs(), st.integers(0, 50), st.sampled_from(["any", "executed"]), st.data())
def test_unrelated_variables_leave_pruned_factored_sets_unchanged(case, seed, branch, data):
    """With the experiments' pruning (0.02) and >= 400 rows, adding variables unrelated to the options
    leaves every φ exactly unchanged, and no added variable enters any φ.

    For a randomly changing added variable this is a statement about chance: at 400 rows its tree's
    best chance split stays far below 0.02 (measured: 0 of 300 such variables entered a φ; at 100 rows
    12 % did, at 200 rows 0.3 %)."""
    log, truth, _ = case
    _, _, extended = draw_unrelated(data, log)
    params = {"random_state": seed, "branch": branch, "min_impurity_decrease": PRUNED}
    original = fit(log, **params)
    assert original == expected(truth, set(), "none")
    assert fit(extended, **params) == original


@PROPERTY
@given(clean_logs(), st.integers(0, 50), st.sampled_from(["any", "executed"]), st.data())
def test_unrelated_variables_leave_unpruned_factored_sets_of_the_original_variables_unchanged(
    case, seed, branch, data
):
    """With fully grown trees, adding unrelated variables leaves φ of the original variables unchanged;
    only a randomly changing added variable may enter a φ (its tree overfits its noise on options)."""
    log, truth, _ = case
    columns, names, extended = draw_unrelated(data, log)
    params = {"random_state": seed, "branch": branch, "min_impurity_decrease": 0.0}
    original = fit(log, **params)
    assert original == expected(truth, set(), "none")
    grown = fit(extended, **params)
    added = set(names)
    assert {o: phi - added for o, phi in grown.items()} == original
    deterministic = {name for (kind, _, _), name in zip(columns, names, strict=True) if kind != "random"}
    assert all(not phi & deterministic for phi in grown.values())
