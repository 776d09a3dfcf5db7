"""`rig validate`: JSON contract, report files and error exits."""

import json

import pytest

from rig_nodes.cli import main
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG

PAIR_KEYS = {"mode", "analytical_hz", "fe_hz", "relative_error", "mac"}


def test_json_contract_report_files_and_table(tmp_path, capsys):
    assert main(["validate", "--output", str(tmp_path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for case in ("coupled", "lp_alone", "hp_alone"):
        rows = data[case]
        assert [r["mode"] for r in rows] == [1, 2, 3]
        for r in rows:
            assert PAIR_KEYS <= set(r)
            assert r["relative_error"] == pytest.approx(r["fe_hz"] / r["analytical_hz"] - 1)
            assert 0.0 <= r["mac"] <= 1.0 + 1e-12
        assert len(data["characters"][case]["analytical"]) == 3
        assert data["characters"][case]["fe"] == [r["fe_character"] for r in rows]
    assert data["accepted"] is True
    assert all(abs(r["relative_error"]) <= 0.05 and r["mac"] >= 0.9 for r in data["coupled"])
    # The paper's Table 1 model is ~58 Hz first; both models must be there, not a stub.
    assert 50 < data["coupled"][0]["analytical_hz"] < 70
    assert data["mapping"]["bearing_stiffness_N_per_m"]["B2"] > 2.8e5
    saved = json.loads((tmp_path / "validation.json").read_text())
    assert saved["coupled"] == data["coupled"]
    for name in data["figures"].values():
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (tmp_path / "validation.md").read_text()
    assert "## Coupled dual-rotor system" in text and "Why:" in text
    assert f"{data['coupled'][0]['fe_hz']:.2f}" in text
    # Without --json: the coupled table on stdout.
    assert main(["validate", "--output", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "acceptance met" in out and f"{data['coupled'][1]['fe_hz']:.2f}" in out


def test_config_without_fe_section_is_an_error(tmp_path, capsys):
    text = DEFAULT_ROTOR_CONFIG.read_text()
    cut = tmp_path / "rotor.yaml"
    cut.write_text(text[:text.index("\nfe:\n")] + "\n")
    assert main(["validate", "--config", str(cut), "--output", str(tmp_path)]) == 2
    assert "fe: missing section" in capsys.readouterr().err
