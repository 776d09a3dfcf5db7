"""The paper's default rotor keeps its matrices through every refactor of the description.

fixtures/default_matrices.npz holds M, K, C, G of config/rotor.yaml (lumped and FE)
computed at the branch point of issue 17, before the rotor description was
generalised (make_default_matrices.py says how). Today's model must reproduce them
to round-off: the general topology reads the paper's rotor into the same equations.
"""

from __future__ import annotations

import numpy as np
import pytest
from make_default_matrices import FIXTURE, default_matrices

MATRICES = ("M", "K", "C", "G_LP", "G_HP", "probe_matrix", "bearing_stiffness_map",
            "bearing_damping_map")


@pytest.fixture(scope="module")
def pinned():
    with np.load(FIXTURE) as data:
        return dict(data)


@pytest.fixture(scope="module")
def today():
    return default_matrices()


@pytest.mark.parametrize("model", ["lumped", "fe"])
@pytest.mark.parametrize("name", MATRICES)
def test_matrix_equals_the_pinned_one_to_round_off(pinned, today, model, name):
    want, got = pinned[f"{model}.{name}"], today[f"{model}.{name}"]
    assert got.shape == want.shape
    scale = np.abs(want).max()
    assert np.abs(got - want).max() <= 1e-12 * scale


@pytest.mark.parametrize("model", ["lumped", "fe"])
def test_names_and_ratio_are_the_pinned_ones(pinned, today, model):
    for key in ("probe_channels", "bearing_channels", "dof_labels"):
        assert today[f"{model}.{key}"].tolist() == pinned[f"{model}.{key}"].tolist()
    assert float(today[f"{model}.speed_ratio"]) == float(pinned[f"{model}.speed_ratio"]) == 1.5


def test_fe_reduction_basis_spans_the_pinned_space(pinned, today):
    """The basis columns may come out rotated within degenerate pairs; the space they
    span (the M-orthogonal projector B Bᵀ M) is what the solvers see."""
    m = pinned["fe.M"]
    want = pinned["fe.basis"] @ pinned["fe.basis"].T @ m
    got = today["fe.basis"] @ today["fe.basis"].T @ m
    assert np.abs(got - want).max() <= 1e-9 * np.abs(want).max()
