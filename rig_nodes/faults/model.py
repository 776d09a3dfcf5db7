"""The interface a fault model implements (docs/faults.md, "Adding a fault kind").

A kind is a `FaultKind`: its name, parameters (`spec.Param`), source, signature
and a `build(system, params, where)` that returns a `FaultForce`:

* ``rows`` (m, n_dof): the physical coordinates the fault acts on,
  u = rows @ q (found by name with `rig_nodes.faults.points`, never by index);
  the generalised force is rowsᵀ f, so f is the force (N) or moment (N·m) on
  the rotor in those coordinates;
* ``values``: the kind's numbers (float64, SI), read by its force function;
* ``state_size``: floats of internal state the force function may keep
  (e.g. a contact flag), zero at the start;
* ``stiff_rate``: sqrt(contact stiffness / effective mass), rad/s, of a stiff
  contact; the integrator sub-steps so that stiff_rate · step <= 0.02;
* ``uses_displacement`` / ``uses_velocity``: whether the force reads u / v
  (the integrator computes them only when some active fault does).

The force itself is a numba function of the kind's module,

    @njit(cache=True)
    def force(p, state, t, u, v, psi, omega, wdot, out):   # out[:] = f(u, v, t, Ψ, Ω)

(p = values, u/v = displacement/velocity of the m coordinates, psi/omega/wdot
the (LP, HP) shaft angles, speeds and accelerations), dispatched by the kind's
``code`` in `rig_nodes.sim.fault_kernel._dispatch` (one ``elif`` per kind).
The integrator (rig_nodes/sim/faulted.py) calls it once per (sub-)step while
the fault is active and adds rowsᵀ f to the rotor's equations.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from rig_nodes.faults.spec import Param


@dataclass(frozen=True)
class FaultForce:
    rows: np.ndarray
    values: np.ndarray
    state_size: int = 0
    stiff_rate: float = 0.0        # rad/s of the stiffest contact (sets the sub-steps)
    uses_displacement: bool = True  # False: f depends on t, Ψ, Ω only (u is not computed)
    uses_velocity: bool = False     # True: the force reads v (computed only then)


@dataclass(frozen=True)
class FaultKind:
    name: str
    code: int                                  # dispatch code in fault_kernel._dispatch
    summary: str
    params: tuple[Param, ...]
    build: Callable[[Any, dict, str], FaultForce]
    source: str = ""
    signature: str = ""
    validate: Callable[[dict, str], None] | None = None
    force: Callable | None = None              # the module's njit force (for references)

    def check(self, params: dict, where: str) -> None:
        if self.validate is not None:
            self.validate(params, where)

    def to_dict(self) -> dict:
        return {"kind": self.name, "summary": self.summary, "source": self.source,
                "signature": self.signature, "params": [p.to_dict() for p in self.params]}
