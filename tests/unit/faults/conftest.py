"""Fixtures of the fault tests: the default lumped rotor with its unbalance."""

import pytest

from rig_nodes.model.config import load_rotor_config
from rig_nodes.model.registry import build_model
from rig_nodes.model.unbalance import default_unbalances


@pytest.fixture(scope="session")
def lumped_default():
    cfg = load_rotor_config()
    return build_model("lumped", cfg), default_unbalances(cfg)
