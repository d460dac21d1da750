"""Hypothesis strategies for random generators in tdlkit's JSON dict format.

A generator is ``{"states": n, "initial": i, "events": [{"name", "controllable"}],
"transitions": [[src, event index or None for ε, dst], ...], "marked": [...]}``.

Event names come from a small pool (:data:`EVENT_POOL`) so that the operands of a product
share events; within one example the controllability of a name is fixed by one
:func:`controllability` map, so shared events agree on it. Transitions are drawn as a list of
triples, which shrinks well: a failing case shrinks towards fewer transitions, fewer states and
lower indices.
"""

from __future__ import annotations

from typing import Any

from hypothesis import strategies as st

Dict = dict[str, Any]

#: Event names: short ones, a few dotted ones (tdlkit's ``agent.event`` style) and one that
#: libFAUDES writes quoted in ``.gen`` files (``_x``).
EVENT_POOL: tuple[str, ...] = ("a", "b", "c", "d", "_x", "A.go", "B.obst", "u_1")

#: Upper bound of states in a random generator (the issue's range is 1..12).
MAX_STATES = 12


@st.composite
def controllability(
    draw: st.DrawFn, pool: tuple[str, ...] = EVENT_POOL, bias: int = 1
) -> dict[str, bool]:
    """A map ``name -> controllable`` over the whole pool; ``bias`` controllable events for
    every uncontrollable one on average."""
    flag = st.sampled_from([True] * bias + [False])
    flags = draw(st.lists(flag, min_size=len(pool), max_size=len(pool)))
    return dict(zip(pool, flags, strict=True))


@st.composite
def alphabets(
    draw: st.DrawFn,
    pool: tuple[str, ...] = EVENT_POOL,
    min_size: int = 1,
    max_size: int = 4,
) -> list[str]:
    """A list of distinct event names drawn from ``pool``, in pool order."""
    chosen = draw(
        st.lists(st.sampled_from(pool), min_size=min_size, max_size=max_size, unique=True)
    )
    return [n for n in pool if n in chosen]


@st.composite
def generators(
    draw: st.DrawFn,
    *,
    alphabet: list[str] | None = None,
    contr: dict[str, bool] | None = None,
    min_states: int = 1,
    max_states: int = MAX_STATES,
    deterministic: bool | None = None,
    epsilon: bool = False,
    density: float | None = None,
    marked: str = "random",
    initial_zero: bool = False,
    extra_events: bool = True,
    connected: bool | None = None,
    recurrent: bool = False,
) -> Dict:
    """A random generator.

    - ``alphabet``: the declared events (default: drawn from the pool); ``contr`` their
      controllability (default: drawn).
    - ``deterministic``: True (one successor per state and event, no ε), False (may be
      nondeterministic), None (draw which).
    - ``epsilon``: allow ε transitions (only when not deterministic).
    - ``density``: mean transitions per state and event (default drawn from 0.2..1.5).
    - ``marked``: ``"random"`` (any subset), ``"dense"`` (each state marked with probability
      about 2/3), ``"all"``, ``"none"``.
    - ``initial_zero``: initial state 0 instead of a drawn one.
    - ``extra_events``: the declared alphabet may contain events no transition uses.
    - ``connected``: start with a random spanning tree from the initial state, so that every
      state is reachable (None: draw whether); more transitions are drawn on top.
    - ``recurrent``: every state without outgoing transition gets one back to the initial
      state (fewer deadlocks: plants whose supervisor is neither empty nor everything).
    """
    if alphabet is None:
        alphabet = draw(alphabets())
    if contr is None:
        contr = draw(controllability())
    if deterministic is None:
        deterministic = draw(st.booleans())
    n = draw(st.integers(min_states, max_states))
    k = len(alphabet)
    if density is None:
        density = draw(st.sampled_from([0.2, 0.4, 0.7, 1.0, 1.5]))
    max_trans = max(1, round(n * max(k, 1) * density))
    labels: list[int | None] = list(range(k))
    if epsilon and not deterministic:
        labels.append(None)
    if connected is None:
        connected = draw(st.booleans())
    initial = 0 if initial_zero else draw(st.integers(0, n - 1))
    transitions: list[list[int | None]] = []
    if labels:
        raw: list[tuple[int, int | None, int]] = []
        if connected and n > 1:
            # state order: a permutation placing the initial state first; each later state
            # gets a parent among the earlier ones
            order = [initial] + [q for q in range(n) if q != initial]
            for i in range(1, n):
                parent = order[draw(st.integers(0, i - 1))]
                raw.append((parent, draw(st.sampled_from(labels)), order[i]))
        triple = st.tuples(st.integers(0, n - 1), st.sampled_from(labels), st.integers(0, n - 1))
        raw += draw(st.lists(triple, max_size=max_trans))
        seen: set[Any] = set()
        for t in raw:
            key = (t[0], t[1]) if deterministic else t
            if key not in seen:
                seen.add(key)
                transitions.append(list(t))
        if recurrent:
            busy = {t[0] for t in transitions}
            for q in range(n):
                if q not in busy:
                    transitions.append([q, draw(st.sampled_from(labels)), initial])
        transitions.sort(key=lambda t: (t[0], _key(t[1]), t[2]))
    if marked == "all":
        marks = list(range(n))
    elif marked == "none":
        marks = []
    elif marked == "dense":
        flags = draw(st.lists(st.sampled_from([True, True, False]), min_size=n, max_size=n))
        marks = [i for i, f in enumerate(flags) if f]
    else:
        marks = sorted(draw(st.sets(st.integers(0, n - 1))))
    declared = list(alphabet)
    if not extra_events:
        used = {t[1] for t in transitions}
        declared = [name for i, name in enumerate(alphabet) if i in used]
        remap = {alphabet.index(name): j for j, name in enumerate(declared)}
        transitions = [[s, None if e is None else remap[e], d] for s, e, d in transitions]
    return {
        "states": n,
        "initial": initial,
        "events": [{"name": name, "controllable": contr.get(name, False)} for name in declared],
        "transitions": transitions,
        "marked": marks,
    }


def _key(e: int | None) -> int:
    return -1 if e is None else e


def is_deterministic(d: Dict) -> bool:
    """No ε and at most one successor per (state, event)."""
    seen: set[tuple[int, int]] = set()
    for s, e, _ in d["transitions"]:
        if e is None or (s, e) in seen:
            return False
        seen.add((s, e))
    return True


def has_epsilon(d: Dict) -> bool:
    """Whether some transition of ``d`` is an ε transition."""
    return any(e is None for _, e, _ in d["transitions"])


@st.composite
def products(
    draw: st.DrawFn,
    *,
    min_operands: int = 2,
    max_operands: int = 3,
    max_states: int = 6,
    deterministic: bool | None = None,
    epsilon: bool = False,
) -> list[Dict]:
    """Operands of a product: generators over overlapping alphabets with one controllability.

    ``max_states`` is per operand (products of 3 operands of 6 states stay small enough for
    language comparisons with libFAUDES).
    """
    contr = draw(controllability())
    count = draw(st.integers(min_operands, max_operands))
    return [
        draw(
            generators(
                alphabet=draw(alphabets(max_size=4)),
                contr=contr,
                max_states=max_states,
                deterministic=deterministic,
                epsilon=epsilon,
                connected=draw(st.sampled_from([True, True, False])),
                marked=draw(st.sampled_from(["dense", "random"])),
            )
        )
        for _ in range(count)
    ]


@st.composite
def plant_spec(
    draw: st.DrawFn, *, same_alphabet: bool | None = None, max_states: int = 8
) -> tuple[Dict, Dict]:
    """A deterministic plant and a deterministic spec, as libFAUDES' ``SupCon`` requires.

    The spec's alphabet equals the plant's, or (``same_alphabet=False``) is a non-empty subset
    of it; the oracle then self-loops the missing events (the usual convention). Over the same
    alphabet the spec is a random generator or a *sub-model* of the plant (the plant with some
    transitions and marks removed), which makes controllability cuts that do not wipe out the
    whole language frequent.
    """
    contr = dict(draw(controllability(bias=2)))
    alphabet = draw(alphabets(min_size=2, max_size=4))
    # at least one controllable and one uncontrollable event, or there is nothing to cut
    contr[alphabet[0]], contr[alphabet[1]] = True, False
    if same_alphabet is None:
        same_alphabet = draw(st.booleans())
    if same_alphabet:
        spec_alphabet = alphabet
    else:
        spec_alphabet = draw(alphabets(pool=tuple(alphabet), min_size=1, max_size=len(alphabet)))
    plant = draw(
        generators(
            alphabet=alphabet,
            contr=contr,
            max_states=max_states,
            deterministic=True,
            marked=draw(st.sampled_from(["dense", "dense", "random"])),
            initial_zero=True,
            density=draw(st.sampled_from([0.5, 0.8, 1.0, 1.5])),
            connected=True,
            recurrent=draw(st.booleans()),
        )
    )
    if draw(st.booleans()) and 0 not in plant["marked"]:
        plant["marked"] = [0, *plant["marked"]]
    if draw(st.booleans()):
        plant = _controllable_start(plant, [contr[name] for name in alphabet])
    kinds = (
        ["cut", "submodel", "cut", "permissive", "random"]
        if same_alphabet
        else ["permissive", "random"]
    )
    kind = draw(st.sampled_from(kinds))
    if kind == "cut":
        # the plant without one or two of its uncontrollable moves: a controllability cut
        unc = [i for i, t in enumerate(plant["transitions"]) if not contr[alphabet[t[1]]]]
        gone = set(draw(st.lists(st.sampled_from(unc), min_size=1, max_size=2))) if unc else set()
        trans = [t for i, t in enumerate(plant["transitions"]) if i not in gone]
        return plant, {**plant, "transitions": trans}
    if kind == "submodel":
        trans = plant["transitions"]
        drop = st.sampled_from([True, True, True, False])
        keep = draw(st.lists(drop, min_size=len(trans), max_size=len(trans)))
        marks = plant["marked"]
        unmark = draw(st.sets(st.sampled_from(marks), max_size=2)) if marks else set()
        spec = {
            **plant,
            "transitions": [t for t, k in zip(trans, keep, strict=True) if k],
            "marked": [q for q in marks if q not in unmark],
        }
        return plant, spec
    spec = draw(
        generators(
            alphabet=spec_alphabet,
            contr=contr,
            max_states=max_states,
            deterministic=True,
            marked=draw(st.sampled_from(["dense", "all", "random"])),
            initial_zero=True,
            density=draw(st.sampled_from([0.5, 0.8, 1.0])),
            connected=draw(st.booleans()),
        )
    )
    if kind == "permissive":
        # mostly allow the uncontrollable events: self-loop where the spec has no move
        defined = {(t[0], t[1]) for t in spec["transitions"]}
        loops = []
        for e, name in enumerate(spec_alphabet):
            if contr[name]:
                continue
            for q in range(spec["states"]):
                if (q, e) not in defined and draw(st.sampled_from([True, True, True, False])):
                    loops.append([q, e, q])
        spec["transitions"] = sorted(spec["transitions"] + loops, key=lambda t: (t[0], t[1]))
    return plant, spec
    spec = draw(
        generators(
            alphabet=spec_alphabet,
            contr=contr,
            max_states=max_states,
            deterministic=True,
            marked=draw(st.sampled_from(["dense", "all", "random"])),
            initial_zero=True,
            density=draw(st.sampled_from([0.5, 0.8, 1.0])),
            connected=draw(st.booleans()),
        )
    )
    return plant, spec


def _controllable_start(d: Dict, contr: list[bool]) -> Dict:
    """``d`` with the uncontrollable moves out of the initial state relabelled to controllable
    events unused there (dropped when none is left): the supervisor then has a choice at the
    start, so a controllability cut rarely wipes out the whole language."""
    q0 = d["initial"]
    free = [e for e, c in enumerate(contr) if c]
    free = [e for e in free if not any(t[0] == q0 and t[1] == e for t in d["transitions"])]
    out = []
    for s, e, t in d["transitions"]:
        if s == q0 and e is not None and not contr[e]:
            if not free:
                continue
            e = free.pop(0)
        out.append([s, e, t])
    return {**d, "transitions": sorted(out, key=lambda t: (t[0], _key(t[1]), t[2]))}
