"""Bridge between tdlkit's JSON dict format and libFAUDES (the ``faudes`` Python module).

libFAUDES is the oracle of the differential tests (``tests/test_faudes_oracle.py``) and the
peer of the benchmarks (``bench/``). This module converts generators both ways and compares
languages with libFAUDES' own algorithms, so that an answer of tdlkit is checked against a
result computed entirely inside libFAUDES.

What the ``faudes`` module (libFAUDES 2.34.5, SWIG bindings, ``pip install faudes``) offers,
as found by using it:

Importing
    ``import faudes`` prints two ``WARNING: wont do interactive graphics`` lines to stdout when
    matplotlib/pillow are missing; :data:`faudes` below is imported with stdout silenced.
    ``faudes.Version()`` is e.g. ``"libFAUDES 2.34f synthesis-omegaaut-..."``. Every error is a
    plain ``Exception("libFAUDES Exception: ...")``; libFAUDES also prints
    ``FAUDES_EXCEPTION: ...`` to stderr.

Building generators
    ``faudes.Generator()`` is a plain generator; ``faudes.System()`` adds event attributes
    (controllable, observable, forcible). States are positive integer indices (``0`` is not a
    state), optionally named: ``g.InsState(i)`` inserts index ``i``, ``g.InsState("name")``
    inserts a fresh index with that name. ``g.SetInitState(i)`` (several initial states are
    allowed), ``g.SetMarkedState(i)``. Events: ``g.InsEvent(name)``,
    ``g.InsControllableEvent(name)`` / ``g.InsUncontrollableEvent(name)`` (``System`` only),
    ``g.SetControllable(name)``, ``g.Controllable(name) -> bool``, ``g.EventIndex(name)``.
    Events are global symbols: the same name has the same index in every generator.
    ``g.SetTransition(x1, ev, x2)`` takes indices or names. The alphabet is declared, and may
    contain events that no transition uses. There is no ε: every transition has an event.
    ``g.Size()`` counts states, ``g.TransRelSize()`` transitions, ``g.AlphabetSize()`` events;
    iteration is ``it = g.StatesBegin(); while it != g.StatesEnd(): it.Index(); it.Inc()``, and
    likewise ``AlphabetBegin``, ``InitStatesBegin``, ``MarkedStatesBegin`` and ``TransRelBegin``
    (``it.X1()``, ``it.Ev()``, ``it.X2()``). ``g.ToLists()`` / ``Generator.NewFromLists`` and
    ``System.FromLists`` are pure-Python conveniences doing the same. ``faudes.EventSet()`` (a
    ``NameSet``) with ``Insert(name)`` is what ``Project`` and friends take as an alphabet;
    ``g.Alphabet()`` and ``g.ControllableEvents()`` return one.

Operations (each has an in-place/result-argument form and a returning form)
    ``faudes.Parallel(g1, g2)`` or ``faudes.Parallel(GeneratorVector)``: synchronous product,
    shared events synchronise, a state is marked iff all components are; only the accessible
    part is built; states are named ``"x1|x2"``. ``faudes.Accessible(g)``,
    ``faudes.Coaccessible(g)``, ``faudes.Trim(g)`` work in place (the initial state is removed
    when it is not coaccessible, leaving a generator without initial state; the empty
    generator has the empty generated language). ``faudes.Deterministic(g) -> Generator``:
    accessible subset construction. ``faudes.StateMin(g_in, g_out)``: minimal deterministic
    realisation of both the generated and the marked language (the accessible part only; two
    unmarked deadlocks are merged, but a deadlock is never merged with "no transition"); it
    raises on nondeterministic input. ``faudes.Project(g, sigma0) -> Generator``: natural
    projection onto ``sigma0``, returned *deterministic* (not minimal). ``faudes.InvProject(g,
    sigma)`` adds self-loops in place. ``faudes.PrefixClosure(g)`` in place (marks every
    coaccessible state, removes the others).

Verdicts
    ``faudes.LanguageEquality(g1, g2)`` compares the *marked* languages only (alphabets are not
    compared) and raises on nondeterministic input ("EmptyLanguageIntersection has not been
    tested for nondeterministic generators"), so both sides are made deterministic first.
    ``faudes.LanguageInclusion`` likewise. Generated languages are compared through copies in
    which every state is marked. ``faudes.IsNonblocking(g)``: structural, every *accessible*
    state is coaccessible (unreachable blocking states do not count; nondeterministic input is
    fine; the empty generator is nonblocking). ``faudes.IsControllable(plant: System, cand)``:
    plant and candidate deterministic with *equal* alphabets; it checks the candidate's
    closed language against the plant's on the product, so a candidate need not be a
    sublanguage of the plant.

Supervisory control
    ``faudes.SupCon(plant: System, spec) -> Generator`` is the supremal controllable
    *nonblocking* sublanguage of ``Lm(plant) ∩ Lm(spec)`` (older libFAUDES called it
    ``SupConNB``; there is no ``SupConNB`` in 2.34). ``faudes.SupConClosed`` is the
    prefix-closed variant. Requirements: plant and spec deterministic (else
    "ControllableConsistencyCheck: ... must be deterministic") and the two alphabets *equal*
    ("Alphabets of generators do not match"); a spec over a sub-alphabet is first extended with
    ``InvProject`` (self-loops of the missing events), which is what :func:`supcon` here does.
    The result is trim; when the language is empty it has no states at all.

``.gen`` text
    ``g.Write(path)`` writes the pretty multi-line format (with ``% statistics`` comments);
    ``g.ToString()`` returns the same tokens on one line; ``g.FromString(text)`` and
    ``g.Read(path)`` / ``faudes.System(path)`` parse either. A ``System`` is written as
    ``<Generator name="..." ftype="System">`` and marks controllable events with ``+C+`` after
    the name in ``<Alphabet>``; a plain ``Generator`` has no attributes (reading it into a
    ``System`` gives no controllable events). Named states are written by name (for products:
    quoted ``"1|2"``). The old format with the name as a quoted string after ``<Generator>`` and
    no attributes is read as well.

ε in tdlkit dicts
    faudes has no ε, so :func:`to_faudes` maps ``None`` events to a fresh uncontrollable event
    (by default ``__eps``) and :func:`language_of` projects it away (``faudes.Project``, which
    determinises): sound for language comparisons. Structural operations (accessible,
    coaccessible, trim, nonblocking) are unaffected by the renaming. In a product, every
    operand must get its *own* fresh name (:data:`EPS` + index), or the ε moves would
    synchronise.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from collections.abc import Iterable, Sequence
from typing import Any

with contextlib.redirect_stdout(io.StringIO()):
    import faudes

__all__ = [
    "EPS",
    "FaudesGen",
    "accessible",
    "alphabet_names",
    "coaccessible",
    "controllable_names",
    "deterministic",
    "empty_language",
    "event_names",
    "from_faudes",
    "gen_text",
    "generated_equal",
    "initial_coaccessible",
    "is_controllable",
    "is_deterministic",
    "is_nonblocking",
    "language_of",
    "marked_equal",
    "minimize",
    "parallel",
    "project",
    "read_gen_text",
    "sizes",
    "sizes_one_eps",
    "supcon",
    "to_faudes",
    "trim",
]

#: Prefix of the fresh event names that stand for ε inside faudes.
EPS = "__eps"

#: A libFAUDES generator (``faudes.Generator`` or its subclass ``faudes.System``).
FaudesGen = Any

Dict = dict[str, Any]


def event_names(d: Dict) -> list[str]:
    """Names of the declared events of a dict generator, in index order."""
    return [e["name"] for e in d["events"]]


def _marked(d: Dict) -> list[int]:
    """The marked states of a dict: ``marked`` if given, else ``success ∪ failure``."""
    if d.get("marked") is not None:
        return list(d["marked"])
    return sorted(set(d.get("success") or []) | set(d.get("failure") or []))


def to_faudes(d: Dict, *, eps: str = EPS, system: bool = True) -> FaudesGen:
    """Build a faudes ``System`` (or plain ``Generator``) from a tdlkit dict.

    State ``i`` of the dict becomes faudes state index ``i + 1``; every declared event is
    inserted (controllable ones as controllable in a ``System``); an ε transition (event
    ``None``) uses the fresh uncontrollable event ``eps``, inserted only when used. A dict with
    ``states == 0`` (or ``initial`` None) gives a generator without initial state.

    >>> g = to_faudes({"states": 2, "initial": 0, "events": [{"name": "a"}],
    ...                "transitions": [[0, 0, 1]], "marked": [1]})
    >>> (g.Size(), g.TransRelSize(), g.IsDeterministic())
    (2, 1, True)
    """
    g = faudes.System() if system else faudes.Generator()
    n = int(d["states"])
    for i in range(n):
        g.InsState(i + 1)
    if n > 0 and d.get("initial") is not None:
        g.SetInitState(int(d["initial"]) + 1)
    names = event_names(d)
    for ev in d["events"]:
        if system and ev.get("controllable", False):
            g.InsControllableEvent(ev["name"])
        else:
            g.InsEvent(ev["name"])
    idx = [g.EventIndex(name) for name in names]
    eps_idx: int | None = None
    for src, e, dst in d["transitions"]:
        if e is None:
            if eps_idx is None:
                g.InsEvent(eps)
                eps_idx = g.EventIndex(eps)
            ev_idx = eps_idx
        else:
            ev_idx = idx[e]
        g.SetTransition(int(src) + 1, ev_idx, int(dst) + 1)
    for m in _marked(d):
        g.SetMarkedState(int(m) + 1)
    return g


def _states(g: FaudesGen) -> list[int]:
    out = []
    it = g.StatesBegin()
    while it != g.StatesEnd():
        out.append(it.Index())
        it.Inc()
    return out


def _set(begin: Any, end: Any) -> list[int]:
    out = []
    it = begin
    while it != end:
        out.append(it.Index())
        it.Inc()
    return out


def alphabet_names(g: FaudesGen) -> list[str]:
    """Event names of a faudes generator's alphabet, in faudes' (index) order."""
    return [g.EventName(i) for i in _set(g.AlphabetBegin(), g.AlphabetEnd())]


def controllable_names(g: FaudesGen) -> set[str]:
    """Controllable event names of a faudes ``System`` (empty for a plain ``Generator``)."""
    if not isinstance(g, faudes.System):
        return set()
    return {name for name in alphabet_names(g) if g.Controllable(name)}


def from_faudes(g: FaudesGen, *, eps: str | None = EPS, empty_as_state: bool = True) -> Dict:
    """Convert a faudes generator to a tdlkit dict.

    States are renumbered densely in faudes index order. Events named with the ``eps`` prefix
    become ε (``None``) transitions and leave the alphabet. A generator without initial state
    (an empty result) becomes one unmarked state without transitions when ``empty_as_state``
    (same marked language; the generated language is then {ε}, not ∅), else ``states: 0``.
    Several initial states raise ``ValueError`` (tdlkit has exactly one).
    """
    states = _states(g)
    index = {q: i for i, q in enumerate(states)}
    inits = _set(g.InitStatesBegin(), g.InitStatesEnd())
    if len(inits) > 1:
        raise ValueError(f"faudes generator has {len(inits)} initial states")
    contr = controllable_names(g)
    names = [n for n in alphabet_names(g) if eps is None or not n.startswith(eps)]
    ev_index = {n: i for i, n in enumerate(names)}
    events = [{"name": n, "controllable": n in contr} for n in names]
    if not inits:
        if empty_as_state:
            return {"states": 1, "initial": 0, "events": events, "transitions": [], "marked": []}
        return {"states": 0, "initial": None, "events": events, "transitions": [], "marked": []}
    transitions = []
    it = g.TransRelBegin()
    while it != g.TransRelEnd():
        name = g.EventName(it.Ev())
        e = None if eps is not None and name.startswith(eps) else ev_index[name]
        transitions.append([index[it.X1()], e, index[it.X2()]])
        it.Inc()
    marked = sorted(index[q] for q in _set(g.MarkedStatesBegin(), g.MarkedStatesEnd()))
    return {
        "states": len(states),
        "initial": index[inits[0]],
        "events": events,
        "transitions": transitions,
        "marked": marked,
    }


def sizes(g: FaudesGen) -> tuple[int, int]:
    """``(states, transitions)`` of a faudes generator."""
    return int(g.Size()), int(g.TransRelSize())


def sizes_one_eps(g: FaudesGen, eps: str = EPS) -> tuple[int, int]:
    """``(states, transitions)`` counting the fresh ε events (``eps`` prefix) as one label: a
    transition relation is a set, so two ε moves between the same states are one for tdlkit
    (in a product, ``(p, q) -ε-> (p, q)`` arises from each component's ε self-loop)."""
    seen: set[tuple[int, int, int]] = set()
    it = g.TransRelBegin()
    while it != g.TransRelEnd():
        ev = it.Ev()
        label = 0 if g.EventName(ev).startswith(eps) else int(ev)
        seen.add((int(it.X1()), label, int(it.X2())))
        it.Inc()
    return int(g.Size()), len(seen)


def _eps_events(g: FaudesGen, eps: str = EPS) -> list[str]:
    return [n for n in alphabet_names(g) if n.startswith(eps)]


def _event_set(names: Iterable[str]) -> Any:
    es = faudes.EventSet()
    for n in names:
        es.Insert(n)
    return es


def language_of(g: FaudesGen, *, generated: bool = False, eps: str = EPS) -> FaudesGen:
    """A deterministic faudes generator whose *marked* language is a language of ``g``.

    ``generated=False``: the marked language Lm(g); ``generated=True``: the generated language
    L(g) (every state marked). ε events (named with the ``eps`` prefix) are projected away.
    """
    h = faudes.Generator(g)
    if generated:
        for q in _states(h):
            h.SetMarkedState(q)
    hidden = _eps_events(h, eps)
    if hidden:
        keep = [n for n in alphabet_names(h) if n not in hidden]
        return faudes.Project(h, _event_set(keep))
    if not h.IsDeterministic():
        return faudes.Deterministic(h)
    return h


def marked_equal(g1: FaudesGen, g2: FaudesGen) -> bool:
    """Lm(g1) == Lm(g2), decided by ``faudes.LanguageEquality`` (ε projected away)."""
    return bool(faudes.LanguageEquality(language_of(g1), language_of(g2)))


def generated_equal(g1: FaudesGen, g2: FaudesGen) -> bool:
    """L(g1) == L(g2) (generated, i.e. closed, languages), decided by libFAUDES."""
    return bool(
        faudes.LanguageEquality(language_of(g1, generated=True), language_of(g2, generated=True))
    )


def empty_language(g: FaudesGen) -> bool:
    """Whether Lm(g) is empty."""
    return bool(faudes.IsEmptyLanguage(language_of(g)))


def is_deterministic(g: FaudesGen) -> bool:
    """At most one initial state and one successor per (state, event); no ε events."""
    return bool(g.IsDeterministic()) and not _eps_events(g)


def parallel(gens: Sequence[FaudesGen]) -> FaudesGen:
    """``faudes.Parallel`` of two or more generators (accessible part only)."""
    if len(gens) == 1:
        return faudes.Generator(gens[0])
    res = faudes.Parallel(gens[0], gens[1])
    for g in gens[2:]:
        res = faudes.Parallel(res, g)
    return res


def accessible(g: FaudesGen) -> FaudesGen:
    """Accessible part (copy)."""
    h = faudes.Generator(g)
    faudes.Accessible(h)
    return h


def coaccessible(g: FaudesGen) -> FaudesGen:
    """Coaccessible part (copy); without initial state if the initial state is blocking."""
    h = faudes.Generator(g)
    faudes.Coaccessible(h)
    return h


def trim(g: FaudesGen) -> FaudesGen:
    """Trim part (copy): accessible and coaccessible states only."""
    h = faudes.Generator(g)
    faudes.Trim(h)
    return h


def initial_coaccessible(g: FaudesGen) -> bool:
    """Whether the initial state of ``g`` reaches a marked state (Lm(g) non-empty)."""
    inits = _set(g.InitStatesBegin(), g.InitStatesEnd())
    if not inits:
        return False
    h = coaccessible(g)
    return any(h.ExistsState(q) for q in inits)


def deterministic(g: FaudesGen, eps: str = EPS) -> FaudesGen:
    """A deterministic generator with the generated *and* marked languages of ``g``:
    ``faudes.Deterministic``, or ``faudes.Project`` away from the ε events if there are any."""
    hidden = _eps_events(g, eps)
    if hidden:
        keep = [n for n in alphabet_names(g) if n not in hidden]
        return faudes.Project(g, _event_set(keep))
    return faudes.Deterministic(g)


def minimize(g: FaudesGen) -> FaudesGen:
    """``faudes.StateMin`` of a deterministic generator (raises on nondeterministic input)."""
    res = faudes.Generator()
    faudes.StateMin(g, res)
    return res


def project(g: FaudesGen, keep: Iterable[str]) -> FaudesGen:
    """``faudes.Project`` onto the events ``keep`` (deterministic result). ε is hidden too."""
    keep = [n for n in keep if not n.startswith(EPS)]
    return faudes.Project(g, _event_set(keep))


def supcon(plant: FaudesGen, spec: FaudesGen) -> FaudesGen:
    """``faudes.SupCon(plant, spec)``; a spec over a sub-alphabet is self-looped first.

    ``plant`` must be a ``System`` (its controllable events are the ones that count); both must
    be deterministic. The result is trim, empty (no states) when nothing survives.
    """
    spec = faudes.Generator(spec)
    missing = set(alphabet_names(plant)) - set(alphabet_names(spec))
    if missing:
        faudes.InvProject(spec, plant.Alphabet())
    extra = set(alphabet_names(spec)) - set(alphabet_names(plant))
    if extra:
        raise ValueError(f"spec has events outside the plant alphabet: {sorted(extra)}")
    return faudes.SupCon(plant, spec)


def is_nonblocking(g: FaudesGen) -> bool:
    """``faudes.IsNonblocking``: every accessible state is coaccessible."""
    return bool(faudes.IsNonblocking(g))


def is_controllable(plant: FaudesGen, cand: FaudesGen) -> bool:
    """``faudes.IsControllable(plant, cand)`` (deterministic, equal alphabets)."""
    return bool(faudes.IsControllable(plant, cand))


def gen_text(g: FaudesGen, *, pretty: bool = True) -> str:
    """The ``.gen`` text of ``g``: the multi-line file format (``Write``) or ``ToString``."""
    if not pretty:
        return str(g.ToString())
    fd, path = tempfile.mkstemp(suffix=".gen")
    os.close(fd)
    try:
        g.Write(path)
        with open(path, encoding="utf-8") as f:
            return f.read()
    finally:
        os.unlink(path)


def read_gen_text(text: str, *, system: bool = True) -> FaudesGen:
    """Parse ``.gen`` text with libFAUDES (``FromString``) into a ``System`` or ``Generator``."""
    g = faudes.System() if system else faudes.Generator()
    g.FromString(text)
    return g
