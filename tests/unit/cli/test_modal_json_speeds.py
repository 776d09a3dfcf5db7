"""`rig modal --json` prints the operating point as given, not its rad/s round trip."""

import json

from rig_nodes.cli import main


def test_modal_json_speeds_are_the_requested_ones(capsys):
    assert main(["modal", "--lp-rpm", "3000", "--json"]) == 0
    out = capsys.readouterr().out
    d = json.loads(out)
    assert (d["lp_rpm"], d["hp_rpm"]) == (3000.0, 4500.0)      # HP at the 1.5 ratio
    assert '"lp_rpm": 3000.0,' in out                          # not 3000.0000000000005
