"""The mixed H2/H∞ game controller of Sec. II alone, for any system feedback-linearisable to
double integrators (13): :class:`Design` (validated against Lemma 1 and Theorem 1) and
:class:`GameController` (P̄(ξ), u*, w*, ξ̇, the HJI certificate at a state).

>>> import numpy as np
>>> from aiauv.h2hinf import Design, GameController
>>> r = lambda d: np.array([[d, -1.0], [-1.0, d]])
>>> design = Design(1, 1.2, 4.5, 1.5, 1.0, r(1.1), r(1.2))
>>> game = GameController(design, np.eye(2), 0.5 * np.eye(2))
>>> x = np.array([0.3, -0.1])
>>> out = game.evaluate(x, x)
>>> sorted(out)
['u', 'w', 'xi_dot']
"""

from ._aiauv import GAMMA_BOUND, Design, DesignError, GameController

__all__ = ["GAMMA_BOUND", "Design", "DesignError", "GameController"]
