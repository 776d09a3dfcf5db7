"""Options and output helpers shared by the model commands."""

from __future__ import annotations

import json
import math
import sys

from rig_nodes import validation as v

# Bounds of the model commands' numeric options, so nothing runs for hours or fills
# the memory (speeds: rig_nodes.model.plausibility.MAX_RPM).
MAX_CAMPBELL_SPEEDS = 2000       # 4 r/min steps over 8000 r/min; each speed is one eig
MAX_UNBALANCE_SPEEDS = 10000     # each speed is one linear solve
MAX_HARMONICS = 20
MAX_UNBALANCES = 64


def number_arg(text: str) -> float:
    """argparse type: any float literal ("1e9", "nan" too), so that the range check
    afterwards can say what is allowed instead of argparse's "invalid int value"."""
    try:
        return float(text)
    except ValueError:
        import argparse
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def count(name: str, value, low: int, high: int) -> int:
    return v.number(name, value, low=low, high=high, integer=True)


def add_model_options(p) -> None:
    p.add_argument("--config", help="rotor config YAML (default: config/rotor.yaml)")
    p.add_argument("--model", default="lumped",
                   help="model: lumped (paper, 16 DOF) or fe (beam finite elements)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--plot", metavar="PNG", help="also write a plot to this PNG file")


def add_speed_law_options(p) -> None:
    p.add_argument("--ratio", type=number_arg,
                   help="HP/LP speed ratio, negative for a counter-rotating HP spool "
                        "(default: the config's HP law)")


def load_system(args):
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.registry import build_model
    check_outputs(args)
    cfg = load_rotor_config(args.config)
    return cfg, build_model(args.model, cfg)


def ratio_of(args):
    from rig_nodes.model.config import MIN_ABS_SPEED_RATIO, SPEED_RATIO
    if getattr(args, "ratio", None) is None:
        return None
    low, high = SPEED_RATIO          # the same range as the config's speed_ratio
    ratio = v.number("--ratio", args.ratio, low=low, high=high, unit="HP/LP")
    if abs(ratio) < MIN_ABS_SPEED_RATIO:
        raise v.fail("--ratio", ratio, f"must be {low:g}..-{MIN_ABS_SPEED_RATIO:g} or "
                                       f"{MIN_ABS_SPEED_RATIO:g}..{high:g} (HP/LP; negative: "
                                       f"counter-rotating HP)")
    return ratio


def rpm(name: str, value, low: float = 0.0) -> float:
    from rig_nodes.model.plausibility import MAX_RPM
    return v.number(name, value, low=low, high=MAX_RPM, unit="r/min")


def output_file(option: str, path: str, suffix: str | None = None):
    """A file this command may write: its folder exists, it is not a folder itself."""
    from pathlib import Path
    p = Path(path)
    if suffix and p.suffix.lower() != suffix:
        raise v.fail(option, path, f"must be a {suffix} file name")
    if p.is_dir():
        raise v.fail(option, path, "is a folder; give a file name")
    if not p.parent.is_dir():
        raise v.fail(option, path, f"its folder {str(p.parent)!r} does not exist")
    return p


def output_dir(option: str, path) -> None:
    from pathlib import Path
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise v.fail(option, str(path), "exists and is not a folder")


def check_outputs(args) -> None:
    """Output paths are checked before any computation (no traceback at the end)."""
    if getattr(args, "plot", None):
        output_file("--plot", args.plot, ".png")


def emit(args, result, extra: dict | None = None) -> None:
    """Table or JSON on stdout; plot if asked."""
    if args.plot:
        try:
            path = result.plot(args.plot)
        except OSError as exc:
            raise v.fail("--plot", args.plot, f"cannot be written ({exc.strerror})") from None
        if not args.json:
            print(f"plot: {path}")
    if args.json:
        data = result.to_dict()
        data.update(extra or {})
        json.dump(_finite(data), sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(result.table())


def _finite(x):
    """JSON has no inf/nan: write them as null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(val) for k, val in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(val) for val in x]
    return x
