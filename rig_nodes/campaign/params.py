"""Parameter paths into a rotor config: `inter_shaft_bearing.B4.ky`, `unbalance[0].amount`.

A path names one `{value, unit, meaning}` parameter of the config file's own
tree (config/rotor.yaml), so every parameter a user can edit can be varied by a
campaign, and nothing else. Setting a value works on a copy of the file's
mapping; the changed mapping goes through the rotor config's own validation
(`rotor_config_from_dict`), so a campaign case is refused for exactly the
reasons a hand-edited file would be.
"""

from __future__ import annotations

import re
from typing import Any

from rig_nodes import validation as v
from rig_nodes.errors import ConfigError

MAX_PATH_CHARS = 200
_TOKEN = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d{1,3}\])*)$")


def parse_path(where: str, path: Any) -> tuple[str | int, ...]:
    """'unbalance[0].amount' -> ('unbalance', 0, 'amount')."""
    if not isinstance(path, str) or not path or len(path) > MAX_PATH_CHARS:
        raise v.fail(where, path, "must be a parameter path such as inter_shaft_bearing.B4.ky "
                                  "or unbalance[0].amount")
    keys: list[str | int] = []
    for part in path.split("."):
        m = _TOKEN.match(part)
        if not m:
            raise v.fail(where, path, "must be a parameter path such as inter_shaft_bearing.B4.ky "
                                      "or unbalance[0].amount (names joined by '.', list "
                                      "indices in [])")
        keys.append(m.group(1))
        keys += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return tuple(keys)


def _is_parameter(node: Any) -> bool:
    return isinstance(node, dict) and "value" in node and "unit" in node


def resolve(where: str, raw: dict, path: str) -> tuple[tuple[str | int, ...], str]:
    """Check that `path` names a parameter of the config mapping `raw`; returns the keys
    and the parameter's unit. One line naming what exists at the level that failed."""
    keys = parse_path(where, path)
    node: Any = raw
    done = ""
    for key in keys:
        if isinstance(key, int):
            if not isinstance(node, list):
                raise v.fail(where, path, f"{done or 'the config'} is not a list")
            if key >= len(node):
                raise v.fail(where, path, f"{done} has {len(node)} entries (index 0.."
                                          f"{len(node) - 1})")
            node = node[key]
            done = f"{done}[{key}]"
            continue
        if not isinstance(node, dict) or _is_parameter(node):
            raise v.fail(where, path, f"{done} is a parameter; the path must end there")
        if key not in node:
            here = [k for k in node if k != "meaning"]
            raise v.fail(where, path, f"no {key!r} in {done or 'the rotor config'}; allowed "
                                      f"there: {', '.join(map(str, here))}")
        node = node[key]
        done = f"{done}.{key}" if done else key
    if not _is_parameter(node):
        inner = ", ".join(str(k) for k in node) if isinstance(node, dict) else "a list"
        raise v.fail(where, path, f"is not a {{value, unit}} parameter of the rotor config "
                                  f"(it holds {inner})")
    return keys, str(node["unit"])


def get_value(raw: dict, keys: tuple[str | int, ...]) -> Any:
    node: Any = raw
    for key in keys:
        node = node[key]
    return node["value"]


def with_values(raw: dict, values: dict[tuple[str | int, ...], float]) -> dict:
    """The config mapping with the parameters at `values` replaced. Copy on write: only
    the containers on the changed paths are copied, the rest is shared with `raw` (which
    is never changed), so a case costs microseconds, not a deep copy of the file."""
    out: Any = dict(raw)
    copied = {id(out)}
    for keys, value in values.items():
        node = out
        for key in keys:
            child = node[key]
            if id(child) not in copied:
                child = dict(child) if isinstance(child, dict) else list(child)
                node[key] = child
                copied.add(id(child))
            node = child
        node["value"] = float(value)
    return out


def rotor_config(raw: dict, source: str):
    """The validated RotorConfig of a (changed) config mapping; ConfigError as one line."""
    from rig_nodes.model.config import rotor_config_from_dict
    try:
        return rotor_config_from_dict(raw, source=source)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None
