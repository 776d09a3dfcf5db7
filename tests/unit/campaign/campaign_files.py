"""Small campaign files and a runner of `rig campaign` as its own process (shared by the
campaign tests; imported by module name)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import yaml

RIG = str(Path(sys.executable).parent / "rig")
B4 = ["inter_shaft_bearing.B4.ky", "inter_shaft_bearing.B4.kz"]
# A case every check of the file passes but whose model is no rotor: the 10 t fan on
# 1 kN/m supports sags 62 m (plausibility.py refuses it when the model is built, i.e. on
# the worker): the campaign records it as failed and goes on.
SAGGING = {"discs.D1.mass": 1e4, "supports.B1.ky": 1e3, "supports.B1.kz": 1e3,
           "supports.B2.ky": 1e3, "supports.B2.kz": 1e3, "flexible_shafts.lpt_shaft.EI": 1.0,
           "connectors.coupling.EI": 1.0}


def b4_cases(points=(1e6, 1e7, 1e8), failing=True, sweep_speeds=120):
    """Model cases: the default rotor, B4 stiffnesses, and optionally the sagging rotor."""
    cases = [{"name": "default"}]
    cases += [{"name": f"B4 {k:.0e}", "set": {B4[0]: k, B4[1]: k}} for k in points]
    if failing:
        cases.append({"name": "sagging", "set": SAGGING})
    return {"name": "b4_small", "kind": "model", "seed": 11,
            "base": {"sweep": {"lp_max_rpm": 8000, "speeds": sweep_speeds}},
            "design": {"cases": cases}}


def b4_grid(points, sweep_speeds=120):
    return {"name": "b4_grid", "kind": "model", "seed": 3,
            "base": {"sweep": {"lp_max_rpm": 8000, "speeds": sweep_speeds}},
            "design": {"grid": [{"name": "B4 stiffness", "paths": B4,
                                 "log": {"from": 1e6, "to": 1e8, "points": points}}]}}


def write(tmp_path, data, name="campaign.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def rig_campaign(cwd, *argv, timeout=600):
    return subprocess.run([RIG, "campaign", *map(str, argv)], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, check=False)


def result_json(proc) -> dict:
    assert "Traceback" not in proc.stderr, proc.stderr
    return json.loads(proc.stdout)


def read_rows(folder) -> list[dict]:
    import pyarrow.parquet as pq
    return sorted(pq.read_table(Path(folder) / "dataset.parquet").to_pylist(),
                  key=lambda r: r["case"])


RUN_DEPENDENT = ("worker", "wall_time_s", "sim_wall_time_s", "bag")


def results_only(rows) -> list[dict]:
    """What a case computed (not where or how fast); an empty value (NaN, null: a column
    of another case) counts as absent."""
    return [{k: x for k, x in r.items() if k not in RUN_DEPENDENT and x is not None
             and not (isinstance(x, float) and math.isnan(x))} for r in rows]
