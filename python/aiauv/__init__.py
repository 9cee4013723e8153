"""aiauv — mixed H2/H∞ collision-avoiding control of an articulated intervention AUV.

Python bindings of the Rust toolkit that implements *Collision Avoidance using Mixed H2/H∞
Control for an Articulated Intervention-AUV*:

- :class:`Scenario` — a scenario as the CLI reads it (TOML), with field access by dotted path;
- :func:`run` — a complete run (ξ(0) search, simulation, summary) with the trajectory as numpy
  arrays (:class:`Result`);
- :class:`Controller` — the deployable controller component, for a simulator loop of your own;
- :class:`Plant` — the simulated plant and the vehicle's multibody model;
- :func:`sweep` — a Monte Carlo study file run as `aiauv sweep` does, its table as columns;
- :mod:`aiauv.h2hinf` — the game controller alone (design, P̄(ξ), u*, w*, ξ̇, HJI).

Errors are raised as subclasses of :class:`AiauvError` carrying the Rust messages.

>>> import aiauv
>>> s = aiauv.Scenario.builtin("paper-case1")
>>> s.set("simulation.t_end", 1.0)
>>> r = aiauv.run(s)
>>> r.stop_reason
'completed'
"""

from ._aiauv import (
    GAMMA_BOUND,
    AiauvError,
    ControlError,
    Controller,
    DesignError,
    ModelError,
    Plant,
    Result,
    Scenario,
    ScenarioError,
    SearchError,
    SimulationError,
    SweepError,
    __version__,
    run,
    sweep,
)
from . import h2hinf

__all__ = [
    "GAMMA_BOUND",
    "AiauvError",
    "ControlError",
    "Controller",
    "DesignError",
    "ModelError",
    "Plant",
    "Result",
    "Scenario",
    "ScenarioError",
    "SearchError",
    "SimulationError",
    "SweepError",
    "__version__",
    "h2hinf",
    "run",
    "sweep",
]
