"""Differential tests: tdlkit against libFAUDES (the ``faudes`` module) on random generators.

Every test draws random generators (``tests/strategies.py``), runs the operation in tdlkit and
in libFAUDES, and compares the answers with libFAUDES' own language equality
(``tests/faudes_bridge.py``). Examples per test: ``TDLKIT_FUZZ_EXAMPLES`` (default
:data:`DEFAULT_EXAMPLES`; ``make fuzz`` raises it); the run is derandomised so CI is
deterministic. With the default the file runs well over 1000 random cases.

Conventions where the two libraries cannot agree literally:

- faudes has no ε: ε transitions become a fresh event that is projected away before languages
  are compared (each product operand gets its own fresh name, so they do not synchronise).
- An empty result (the initial state itself removed: trim of a blocking generator, an empty
  supervisor) is a generator without any state in both libraries (its generated language is
  ∅, not {ε}); the tests require exactly that. The coaccessible part of a generator whose
  initial state is blocking is tdlkit's empty generator, while faudes keeps the other
  coaccessible states (without initial state): same languages, and the tests check both.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

import faudes_bridge as fb
import strategies as gs
import tdlkit
from tdlkit import Automaton
from tdlkit import automata as A

DEFAULT_EXAMPLES = 150

ORACLE = settings(
    max_examples=int(os.environ.get("TDLKIT_FUZZ_EXAMPLES", DEFAULT_EXAMPLES)),
    derandomize=True,
    deadline=None,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

Dict = dict[str, Any]


# --------------------------------------------------------------------------- helpers


def tk(d: Dict) -> Automaton:
    """A tdlkit automaton from a dict."""
    return Automaton.from_dict(d)


def fa(x: Automaton | Dict, *, eps: str = fb.EPS) -> Any:
    """A faudes System from a tdlkit automaton or dict (ε as the fresh event ``eps``)."""
    d = x.to_dict() if isinstance(x, Automaton) else x
    return fb.to_faudes(d, eps=eps)


def names(x: Automaton | Dict) -> set[str]:
    d = x.to_dict() if isinstance(x, Automaton) else x
    return set(fb.event_names(d))


def controllable(x: Automaton | Dict) -> set[str]:
    d = x.to_dict() if isinstance(x, Automaton) else x
    return {e["name"] for e in d["events"] if e.get("controllable", False)}


def assert_same_languages(ours: Any, theirs: Any, *, generated: bool = True) -> None:
    """Marked (and generated) languages of two faudes generators are equal."""
    assert fb.marked_equal(ours, theirs), "marked languages differ"
    if generated:
        assert fb.generated_equal(ours, theirs), "generated languages differ"


def assert_sizes(ours: Automaton, theirs: Any) -> None:
    """tdlkit's automaton has exactly the states and transitions of faudes' generator."""
    assert (ours.num_states, ours.num_transitions) == fb.sizes(theirs)


def is_deterministic(d: Dict) -> bool:
    return gs.is_deterministic(d)


def self_looped(spec: Dict, alphabet: list[str], contr: dict[str, bool]) -> Dict:
    """``spec`` with the events of ``alphabet`` it lacks added as self-loops everywhere."""
    have = fb.event_names(spec)
    missing = [n for n in alphabet if n not in have]
    events = [dict(e) for e in spec["events"]] + [
        {"name": n, "controllable": contr[n]} for n in missing
    ]
    loops = [[q, len(have) + j, q] for q in range(spec["states"]) for j in range(len(missing))]
    return {**spec, "events": events, "transitions": spec["transitions"] + loops}


# --------------------------------------------------------------------------- dict I/O


@ORACLE
@given(gs.generators(epsilon=True))
def test_dict_round_trip(d: Dict) -> None:
    """from_dict/to_dict keep states, initial state, events, transitions and marking."""
    a = tk(d)
    back = a.to_dict()
    assert a.num_states == d["states"]
    assert a.num_transitions == len(d["transitions"])
    assert back["states"] == d["states"]
    assert back["initial"] == d["initial"]
    assert [(e["name"], bool(e.get("controllable"))) for e in back["events"]] == [
        (e["name"], e["controllable"]) for e in d["events"]
    ]
    assert sorted(map(tuple, back["transitions"]), key=str) == sorted(
        map(tuple, d["transitions"]), key=str
    )
    assert sorted(back["marked"]) == sorted(d["marked"])


# --------------------------------------------------------------------------- product


@ORACLE
@given(gs.products(epsilon=True))
def test_product(ops: list[Dict]) -> None:
    """A.product == faudes.Parallel: languages (generated and marked), alphabet,
    controllability, and the same accessible state and transition counts (ε included: a
    private move of its component, a distinct fresh event per operand in faudes; the ε moves
    between the same two states counted once)."""
    ours = A.product(*[tk(d) for d in ops])
    theirs = fb.parallel([fa(d, eps=f"{fb.EPS}{i}") for i, d in enumerate(ops)])
    note(f"tdlkit: {ours.to_dict()}")
    assert_same_languages(fa(ours), theirs)
    assert names(ours) == set().union(*(names(d) for d in ops))
    assert controllable(ours) == set().union(*(controllable(d) for d in ops))
    # ε moves one component (SPEC §2), as a private event does in faudes: same structure
    assert (ours.num_states, ours.num_transitions) == fb.sizes_one_eps(theirs)


@ORACLE
@given(gs.products(min_operands=2, max_operands=2, max_states=10, deterministic=True))
def test_binary_product_deterministic(ops: list[Dict]) -> None:
    """Binary product of deterministic generators: identical accessible product."""
    ours = A.product(tk(ops[0]), tk(ops[1]))
    theirs = fb.parallel([fa(d) for d in ops])
    assert_sizes(ours, theirs)
    assert is_deterministic(ours.to_dict())
    assert_same_languages(fa(ours), theirs)


# --------------------------------------------------------------------------- trim & co.


@pytest.mark.parametrize("op", ["accessible", "coaccessible", "trim"])
@ORACLE
@given(d=gs.generators(epsilon=True))
def test_reachability_parts(op: str, d: Dict) -> None:
    """accessible / coaccessible / trim keep exactly the states and transitions faudes keeps
    (the empty generator when the initial state goes), and the marked language (accessible:
    the generated one too)."""
    ours = getattr(A, op)(tk(d))
    theirs = getattr(fb, op)(fa(d))
    note(f"tdlkit: {ours.to_dict()}")
    if op == "coaccessible" and not fb.initial_coaccessible(fa(d)):
        # faudes keeps the coaccessible states that the initial state does not reach (and no
        # initial state); tdlkit documents the empty generator here: same languages (∅)
        assert (ours.num_states, ours.num_transitions) == (0, 0), "empty generator expected"
    else:
        assert_sizes(ours, theirs)
    assert_same_languages(fa(ours), theirs)
    assert fb.marked_equal(fa(ours), fa(d)), "the marked language changed"
    if op == "accessible":
        assert fb.generated_equal(fa(ours), fa(d)), "the generated language changed"
    if op == "trim" and fb.initial_coaccessible(theirs):
        assert fb.is_nonblocking(fa(ours))
    assert names(ours) == names(d)


# --------------------------------------------------------------------------- (de)terminism


@ORACLE
@given(gs.generators(deterministic=True))
def test_minimize(d: Dict) -> None:
    """On accessible deterministic input, A.minimize has faudes.StateMin's state count and
    the same languages."""
    acc = A.accessible(tk(d))
    ours = A.minimize(acc)
    theirs = fb.minimize(fa(d))
    note(f"tdlkit: {ours.to_dict()}")
    assert ours.num_states == fb.sizes(theirs)[0]
    assert ours.num_transitions == fb.sizes(theirs)[1]
    assert is_deterministic(ours.to_dict())
    assert_same_languages(fa(ours), fa(d))


@ORACLE
@given(gs.generators(deterministic=False, epsilon=True))
def test_minimize_nondeterministic(d: Dict) -> None:
    """On any input (nondeterministic, ε), A.minimize is the minimal deterministic generator
    of both languages, unique up to renaming: faudes.StateMin of a deterministic equivalent."""
    ours = A.minimize(tk(d))
    theirs = fb.minimize(fb.deterministic(fa(d)))
    note(f"tdlkit: {ours.to_dict()}")
    assert is_deterministic(ours.to_dict())
    assert (ours.num_states, ours.num_transitions) == fb.sizes(theirs)
    assert_same_languages(fa(ours), fa(d))


@ORACLE
@given(gs.generators(deterministic=False, epsilon=True))
def test_determinize(d: Dict) -> None:
    """A.determinize is deterministic and language equal to its input (faudes
    Deterministic / Project for ε); ε-free, it has the subset construction's state count."""
    ours = A.determinize(tk(d))
    note(f"tdlkit: {ours.to_dict()}")
    assert is_deterministic(ours.to_dict())
    assert_same_languages(fa(ours), fa(d))
    if not gs.has_epsilon(d):
        assert fb.sizes(fb.faudes.Deterministic(fa(d)))[0] == ours.num_states


@ORACLE
@given(st.data())
def test_project(data: st.DataObject) -> None:
    """A.project(a, events) is language equal to faudes.Project onto the same events."""
    d = data.draw(gs.generators(epsilon=True))
    keep = data.draw(gs.alphabets(pool=tuple(fb.event_names(d)), min_size=0))
    ours = A.project(tk(d), keep)
    theirs = fb.project(fa(d), keep)
    note(f"keep={keep} tdlkit: {ours.to_dict()}")
    assert_same_languages(fa(ours), theirs)
    assert names(ours) == set(keep)


# --------------------------------------------------------------------------- supervisory control


def check_supcon(plant: Dict, spec: Dict, ours: Automaton) -> None:
    theirs = fb.supcon(fa(plant), fa(spec))
    note(f"faudes: {fb.from_faudes(theirs)}")
    note(f"tdlkit: {ours.to_dict()}")
    assert_same_languages(fa(ours), theirs)
    assert fb.is_nonblocking(fa(ours))
    if fb.sizes(theirs)[0] == 0:
        assert (ours.num_states, ours.num_transitions) == (0, 0), "empty supervisor expected"
    elif names(ours) == names(plant):
        assert fb.is_controllable(fa(plant), fa(ours))


@ORACLE
@given(gs.plant_spec(same_alphabet=True))
def test_supcon(ps: tuple[Dict, Dict]) -> None:
    """A.supcon == faudes.SupCon (generated and marked languages), same alphabets."""
    plant, spec = ps
    check_supcon(plant, spec, A.supcon(tk(plant), tk(spec)))


@ORACLE
@given(gs.plant_spec(same_alphabet=False))
def test_supcon_sub_alphabet(ps: tuple[Dict, Dict]) -> None:
    """A spec over a sub-alphabet: with the missing events self-looped, A.supcon equals
    faudes.SupCon; given as is, tdlkit either refuses it with its own error (libFAUDES'
    rule) or applies the same self-loop convention."""
    plant, spec = ps
    contr = {e["name"]: e["controllable"] for e in plant["events"]}
    looped = self_looped(spec, fb.event_names(plant), contr)
    check_supcon(plant, spec, A.supcon(tk(plant), tk(looped)))
    try:
        raw = A.supcon(tk(plant), tk(spec))
    except Exception as exc:
        assert type(exc).__module__.split(".")[0] == "tdlkit", f"not a tdlkit error: {exc!r}"
        return
    check_supcon(plant, spec, raw)


@st.composite
def nondeterministic_plant_spec(draw: st.DrawFn) -> tuple[Dict, Dict]:
    """A plant/spec pair made nondeterministic: extra transitions that duplicate an event out
    of a state, and ε moves."""
    plant, spec = draw(gs.plant_spec())
    out = []
    for d in (plant, spec):
        n, k = d["states"], len(d["events"])
        extra = draw(
            st.lists(
                st.tuples(
                    st.integers(0, n - 1),
                    st.sampled_from([None, *range(k)]),
                    st.integers(0, n - 1),
                ),
                max_size=4,
            )
        )
        trans = d["transitions"] + [list(t) for t in extra if list(t) not in d["transitions"]]
        out.append({**d, "transitions": trans})
    return out[0], out[1]


def det_system(d: Dict) -> Any:
    """A deterministic faudes System with both languages of ``d`` and its controllability."""
    g = fb.faudes.System(fb.deterministic(fa(d)))
    for name in controllable(d):
        g.SetControllable(name)
    return g


@ORACLE
@given(nondeterministic_plant_spec())
def test_supcon_nondeterministic(ps: tuple[Dict, Dict]) -> None:
    """tdlkit determinises nondeterministic (ε) inputs of supcon: the result equals
    faudes.SupCon of deterministic equivalents (supcon depends on the languages only)."""
    plant, spec = ps
    ours = A.supcon(tk(plant), tk(spec))
    theirs = fb.supcon(det_system(plant), det_system(spec))
    note(f"faudes: {fb.from_faudes(theirs)}")
    note(f"tdlkit: {ours.to_dict()}")
    assert_same_languages(fa(ours), theirs)
    assert is_deterministic(ours.to_dict())


@ORACLE
@given(gs.plant_spec(same_alphabet=True), st.data())
def test_supcon_foreign_event(ps: tuple[Dict, Dict], data: st.DataObject) -> None:
    """A spec with an event the plant lacks is refused by both libraries (faudes: alphabets
    do not match; tdlkit: its own error), by supcon and by is_controllable alike."""
    plant, spec = ps
    spec = {**spec, "events": [*spec["events"], {"name": "_foreign", "controllable": True}]}
    if data.draw(st.booleans()):
        spec["transitions"] = [*spec["transitions"], [0, len(spec["events"]) - 1, 0]]
    with pytest.raises(Exception, match="Alphabets of generators do not match"):
        fb.faudes.SupCon(fa(plant), fb.faudes.Generator(fa(spec)))
    for op in (A.supcon, A.is_controllable):
        with pytest.raises(tdlkit.TdlkitError):
            op(tk(plant), tk(spec))


@ORACLE
@given(gs.generators(epsilon=True, marked="random"))
def test_is_nonblocking(d: Dict) -> None:
    """A.is_nonblocking agrees with faudes.IsNonblocking (every reachable state coreachable)."""
    assert A.is_nonblocking(tk(d)) == fb.is_nonblocking(fa(d))


@st.composite
def plant_candidate(draw: st.DrawFn) -> tuple[Dict, Dict]:
    """A deterministic plant and a deterministic candidate over the same alphabet: a random
    generator, the trim product of the plant with a random spec, or faudes' supervisor."""
    plant, spec = draw(gs.plant_spec(same_alphabet=True))
    kind = draw(st.sampled_from(["random", "product", "supcon"]))
    if kind == "random":
        contr = {e["name"]: e["controllable"] for e in plant["events"]}
        cand = draw(
            gs.generators(
                alphabet=fb.event_names(plant),
                contr=contr,
                max_states=8,
                deterministic=True,
                initial_zero=True,
            )
        )
    elif kind == "product":
        cand = fb.from_faudes(fb.trim(fb.parallel([fa(plant), fa(spec)])))
    else:
        cand = fb.from_faudes(fb.supcon(fa(plant), fa(spec)))
    # same declared alphabet as the plant (faudes requires it)
    return plant, _with_alphabet(cand, plant)


def _with_alphabet(cand: Dict, plant: Dict) -> Dict:
    """``cand`` re-declared over the plant's events (same names, same controllability)."""
    old = fb.event_names(cand)
    new = fb.event_names(plant)
    remap = {i: new.index(n) for i, n in enumerate(old)}
    return {
        **cand,
        "events": [dict(e) for e in plant["events"]],
        "transitions": [[s, None if e is None else remap[e], t] for s, e, t in cand["transitions"]],
    }


@ORACLE
@given(plant_candidate())
def test_is_controllable(pc: tuple[Dict, Dict]) -> None:
    """A.is_controllable agrees with faudes.IsControllable."""
    plant, cand = pc
    expected = fb.is_controllable(fa(plant), fa(cand))
    note(f"faudes says {expected}")
    assert A.is_controllable(tk(plant), tk(cand)) == expected


@ORACLE
@given(st.data())
def test_language_equal(data: st.DataObject) -> None:
    """A.language_equal agrees with faudes.LanguageEquality on marked languages and, with
    ``generated=True``, on generated languages, for pairs that are equal by construction
    about half of the time."""
    d = data.draw(gs.generators(epsilon=True))
    kind = data.draw(st.sampled_from(["deterministic", "minimal", "mutated", "random"]))
    if kind == "deterministic":
        other = fb.from_faudes(fb.language_of(fa(d)))
    elif kind == "minimal":
        other = fb.from_faudes(fb.minimize(fb.language_of(fa(d))))
    elif kind == "mutated":
        other = dict(d)
        if d["transitions"]:
            i = data.draw(st.integers(0, len(d["transitions"]) - 1))
            other["transitions"] = d["transitions"][:i] + d["transitions"][i + 1 :]
        else:
            other["marked"] = [] if d["marked"] else [d["initial"]]
    else:
        other = data.draw(gs.generators(alphabet=fb.event_names(d), epsilon=True))
    other = _with_alphabet(other, d)
    if data.draw(st.booleans()):
        # languages are sets of strings: an extra declared, unused event changes nothing
        extra = {"name": "_unused", "controllable": False}
        other = {**other, "events": [*other["events"], extra]}
    expected = fb.marked_equal(fa(d), fa(other))
    expected_gen = fb.generated_equal(fa(d), fa(other))
    note(f"{kind}: faudes says marked {expected}, generated {expected_gen}; other={other}")
    assert A.language_equal(tk(d), tk(other)) == expected
    assert A.language_equal(tk(d), tk(other), generated=True) == expected_gen


# --------------------------------------------------------------------------- .gen files


@st.composite
def faudes_written(draw: st.DrawFn) -> tuple[Dict, str, bool]:
    """A generator as libFAUDES writes it: plain or ``System``, pretty or one-line, with
    numbered states (possibly with gaps) or named product states. Returns the dict it stands
    for (via the bridge), the text, and whether it was written as a System."""
    d = draw(gs.generators(deterministic=draw(st.booleans())))
    system = draw(st.booleans())
    g = fb.to_faudes(d, system=system)
    shape = draw(st.sampled_from(["plain", "accessible", "product"]))
    if shape == "accessible":
        g = fb.accessible(g)
        if system:
            g = fb.faudes.System(g)
            for n in fb.controllable_names(fa(d)):
                g.SetControllable(n)
    elif shape == "product":
        other = draw(gs.generators(alphabet=fb.event_names(d), max_states=3))
        g = fb.faudes.Parallel(g, fb.to_faudes(other, system=False))
        if system:
            g = fb.faudes.System(g)
            for n in fb.controllable_names(fa(d)):
                g.SetControllable(n)
    pretty = draw(st.booleans())
    return fb.from_faudes(g), fb.gen_text(g, pretty=pretty), system


@ORACLE
@given(faudes_written(), st.booleans())
def test_gen_read(case: tuple[Dict, str, bool], via_file: bool) -> None:
    """faudes writes a .gen, tdlkit reads it: same sizes, alphabet, controllable events and
    languages."""
    d, text, system = case
    note(text)
    if via_file:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "g.gen"
            path.write_text(text, encoding="utf-8")
            ours = Automaton.read_faudes(str(path))
    else:
        ours = Automaton.read_faudes(text)
    theirs = fa(d)
    assert_sizes(ours, theirs)
    assert names(ours) == names(d)
    assert controllable(ours) == (controllable(d) if system else set())
    assert_same_languages(fa(ours), theirs)


@ORACLE
@given(gs.generators())
def test_gen_write(d: Dict) -> None:
    """tdlkit writes a .gen, faudes reads it (as a System): same sizes, alphabet,
    controllable events and languages."""
    text = tk(d).write_faudes()
    note(text)
    theirs = fb.read_gen_text(text)
    assert fb.sizes(theirs) == (d["states"], len(d["transitions"]))
    assert set(fb.alphabet_names(theirs)) == names(d)
    assert fb.controllable_names(theirs) == controllable(d)
    assert_same_languages(fa(d), theirs)
    # and back: tdlkit reads its own output to the same automaton
    again = Automaton.read_faudes(text)
    assert_sizes(again, theirs)
    assert_same_languages(fa(again), theirs)
