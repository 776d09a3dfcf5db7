"""Writes fixtures/default_matrices.npz: M, K, C, G_LP, G_HP of the paper's default
rotor (config/rotor.yaml), lumped and FE, plus the probe and bearing-force maps.

How it was made: run once, at the branch point of issue 17 (commit 1828417, before
the rotor description was generalised), from the repository root:

    PYTHONPATH=$PWD python tests/unit/model/make_default_matrices.py

test_default_matrices_pinned.py compares today's matrices with these to round-off,
so any refactor of the model that changes the paper's rotor fails. Do not
regenerate it to make that test pass: regenerate only for an intended change of
the default model, and say so in the commit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

FIXTURE = Path(__file__).parent / "fixtures" / "default_matrices.npz"


def default_matrices() -> dict[str, np.ndarray]:
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.registry import build_model
    cfg = load_rotor_config()
    out: dict[str, np.ndarray] = {}
    for model in ("lumped", "fe"):
        s = build_model(model, cfg)
        out.update({f"{model}.M": s.M, f"{model}.K": s.K, f"{model}.C": s.C,
                    f"{model}.G_LP": s.G["LP"], f"{model}.G_HP": s.G["HP"],
                    f"{model}.probe_matrix": s.probe_matrix,
                    f"{model}.bearing_stiffness_map": s.bearing_stiffness_map,
                    f"{model}.bearing_damping_map": s.bearing_damping_map,
                    f"{model}.speed_ratio": np.array(s.speed_ratio),
                    f"{model}.probe_channels": np.array([c.name for c in s.probe_channels]),
                    f"{model}.bearing_channels": np.array([c.name for c in s.bearing_channels]),
                    f"{model}.dof_labels": np.array(s.dof_labels)})
        if s.basis is not None:
            out[f"{model}.basis"] = s.basis
    return out


if __name__ == "__main__":
    FIXTURE.parent.mkdir(exist_ok=True)
    np.savez_compressed(FIXTURE, **default_matrices())
    print(f"wrote {FIXTURE}")
