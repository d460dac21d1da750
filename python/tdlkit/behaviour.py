"""Behaviours written in Python.

Subclass :class:`Behaviour`, name the process it implements, and pass it to
:func:`tdlkit.run` (or ``tdl run --behaviours module:Class``); it replaces the built-in
behaviour of that process for the run. The lifecycle verbs are the executor's:

* ``start(params)`` when the supervisor issues the instance's ``start`` event — may be
  called more than once in the object's life (``::`` restarts its left operand);
* ``step(observation, dt)`` once per tick while the instance runs — it must be quick and
  non-blocking: a step that takes longer than ``step_budget`` seconds is interrupted and
  ends its instance with ``failure`` (the watchdog);
* ``stop()`` when the instance leaves its running states (it terminated, or ``#``
  interrupted it).

A behaviour that raises ends its instance with ``failure`` and a trace entry naming the
exception; the run goes on and its trace is kept.

Example:
    >>> class Wander(Behaviour):
    ...     process = "Explore"
    ...     events = ("platform_failure",)
    ...     def step(self, obs, dt):
    ...         return Step(command=(0.3, 0.0))
"""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar


class _Overrun(BaseException):
    """Raised inside a behaviour's step by the watchdog (a BaseException, so a behaviour's
    ``except Exception`` cannot swallow it)."""


@dataclass
class Observation:
    """What a behaviour sees in one tick (odometry frame; nothing here is ground truth)."""

    time: float
    """Simulated seconds."""
    odom: tuple[float, float, float]
    """Odometry pose ``(x, y, θ)``, metres and radians."""
    speed: float
    """Measured forward speed, m/s."""
    turn_rate: float
    """Measured turn rate, rad/s."""
    sonar: list[float | None]
    """One range per transducer, metres (None: no echo)."""
    stereo: list[tuple[float, float]]
    """Stereo obstacle cells, robot frame."""
    bumper: bool
    """The bumper switch."""
    obstacles: list[tuple[float, float]]
    """Obstacles reported by ``obst`` so far (odometry frame)."""
    agents: list[tuple[str, float, float, float]]
    """Other agents: ``(name, x, y, θ)``."""
    platform: str
    """The platform's name."""
    drive_fault: bool = False
    """The drive reports a fault."""
    sensor_fault: bool = False
    """The obstacle sensors report a fault."""


@dataclass
class Step:
    """What one step gives back."""

    events: list[str] = field(default_factory=list)
    """Event labels reported this tick (the process model's names: ``at_goal``, ``obst``)."""
    command: tuple[float, float] | None = None
    """``(forward speed m/s, turn rate rad/s)`` if this behaviour drives."""
    values: list[Any] = field(default_factory=list)
    """Values returned with a successful terminal event (bound by ``R<v>``)."""
    obstacles: list[tuple[float, float]] = field(default_factory=list)
    """Obstacle points carried by an ``obst`` event (odometry frame)."""
    note: str | None = None
    """Why a terminal event happened, for the trace."""


class Params:
    """The parameters of one start: positional (as written in the task) and named."""

    def __init__(self, entries: Sequence[tuple[str | None, Any]]) -> None:
        """Wraps ``(name or None, value)`` pairs."""
        self._entries = list(entries)

    @property
    def positional(self) -> list[Any]:
        """Unnamed parameters, in order."""
        return [v for n, v in self._entries if n is None]

    def get(self, name: str, position: int | None = None, default: Any = None) -> Any:
        """The parameter called ``name``, else the ``position``-th unnamed one, else ``default``."""
        for n, v in self._entries:
            if n == name:
                return v
        pos = self.positional
        if position is not None and position < len(pos):
            return pos[position]
        return default


class Behaviour:
    """Base class of Python behaviours; override ``step`` (and ``start``/``stop`` if needed)."""

    process: ClassVar[str] = ""
    """The process this behaviour implements (e.g. ``"GoTo"``)."""
    events: ClassVar[tuple[str, ...]] = ()
    """The uncontrollable events it may report."""
    step_budget: ClassVar[float] = 0.5
    """Wall-clock seconds a step may take before the watchdog ends the instance."""

    def __init__(self, instance: str) -> None:
        """One object per task instance (``GoTo1``, ``GoTo1[2]`` for a ``::`` copy)."""
        self.instance = instance

    def start(self, params: Params) -> None:
        """Called when the instance starts; may be called again after a stop."""

    def step(self, obs: Observation, dt: float) -> Step | None:
        """One tick of ``dt`` seconds. Quick and non-blocking."""
        return None

    def stop(self) -> None:
        """Called when the instance stops (terminated or interrupted). Idempotent."""


def _raise_in(thread_id: int) -> None:
    ctypes.pythonapi.PyThreadState_SetAsyncExc(
        ctypes.c_ulong(thread_id), ctypes.py_object(_Overrun)
    )


def _as_step(out: Any) -> Step:
    if out is None:
        return Step()
    if isinstance(out, Step):
        return out
    if isinstance(out, tuple) and len(out) == 2:
        events, command = out
        return Step(events=list(events), command=command)
    raise TypeError(f"step must return a Step, (events, command) or None, not {type(out).__name__}")


class _Adapter:
    """What the executor drives: converts data, runs the watchdog, remembers faults."""

    def __init__(self, behaviour: Behaviour) -> None:
        self._b = behaviour
        self._fault: str | None = None
        self._lock = threading.Lock()
        self._in_call = False

    def events(self) -> list[str]:
        return list(type(self._b).events)

    def _guarded(self, fn: Any, *args: Any) -> Any:
        budget = type(self._b).step_budget
        tid = threading.get_ident()

        def fire() -> None:
            with self._lock:
                if self._in_call:
                    _raise_in(tid)

        timer = threading.Timer(budget, fire)
        try:
            with self._lock:
                self._in_call = True
            timer.start()
            try:
                return fn(*args)
            finally:
                with self._lock:
                    self._in_call = False
                timer.cancel()
        except _Overrun:
            self._fault = f"{self._b.instance} overran its step budget of {budget} s"
            return None
        except Exception as exc:
            self._fault = f"{self._b.instance} raised {type(exc).__name__}: {exc}"
            return None

    def start(self, entries: list[tuple[str | None, Any]]) -> None:
        self._fault = None
        self._guarded(self._b.start, Params(entries))

    def step(self, obs: dict[str, Any], dt: float) -> tuple[Any, ...]:
        out = self._guarded(lambda: _as_step(self._b.step(Observation(**obs), dt)))
        s = out if isinstance(out, Step) else Step()
        return (list(s.events), s.command, list(s.values), list(s.obstacles), s.note)

    def stop(self) -> None:
        self._guarded(self._b.stop)

    def fault(self) -> str | None:
        f, self._fault = self._fault, None
        return f


def adapters(classes: Sequence[type[Behaviour]]) -> dict[str, Any]:
    """The factories the executor takes: process name → ``f(instance, process) -> adapter``."""
    out: dict[str, Any] = {}
    for cls in classes:
        if not (isinstance(cls, type) and issubclass(cls, Behaviour)) or not cls.process:
            raise TypeError(f"{cls!r} is not a Behaviour subclass with a `process` name")

        def make(instance: str, process: str, cls: type[Behaviour] = cls) -> _Adapter:
            return _Adapter(cls(instance))

        out[cls.process] = make
    return out


__all__ = ["Behaviour", "Observation", "Params", "Step", "adapters"]
