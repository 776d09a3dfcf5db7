"""Named model builders: every analysis and command picks a model by name.

A builder takes a validated `RotorConfig` and returns a `RotorSystem`. The FE
model registers itself here too, so `--model fe` needs no second code path.
"""

from __future__ import annotations

from collections.abc import Callable

from rig_nodes.errors import RigError
from rig_nodes.model.config import RotorConfig
from rig_nodes.model.lumped import build_lumped
from rig_nodes.model.plausibility import check_modes
from rig_nodes.model.system import RotorSystem

MODEL_BUILDERS: dict[str, Callable[[RotorConfig], RotorSystem]] = {"lumped": build_lumped}


def _load_optional_models() -> None:
    try:  # the FE model lives in its own module; it registers on import
        import rig_nodes.model.fe  # noqa: F401
    except ModuleNotFoundError as exc:
        if exc.name != "rig_nodes.model.fe":
            raise


def model_names() -> list[str]:
    _load_optional_models()
    return list(MODEL_BUILDERS)


def build_model(name: str, cfg: RotorConfig) -> RotorSystem:
    """The named model of a config; ConfigError if its modes are not a rotor's
    (values each in range can still combine into an absurd one: plausibility.py)."""
    _load_optional_models()
    if name not in MODEL_BUILDERS:
        raise RigError(f"model = {name!r}: allowed: {', '.join(MODEL_BUILDERS)}")
    system = MODEL_BUILDERS[name](cfg)
    check_modes(system, cfg.source)
    return system
