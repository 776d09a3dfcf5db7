"""`rig` command line.

Every module in this package that defines ``register(subparsers)`` adds one
sub-command; heavy imports stay inside the command's ``run`` so that
``rig --help`` is instant.
"""

import argparse
import importlib
import pkgutil
import sys

from rig_nodes.errors import RigError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rig", description="Virtual dual-rotor test rig (ROS 2 Jazzy).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
    return parser


def main(argv=None) -> int:
    try:
        return _main(argv)
    except KeyboardInterrupt:
        # A Ctrl-C that no command caught (e.g. while the commands are imported): one
        # line, the shell's status for it, no traceback. Commands that run something
        # handle Ctrl-C themselves and say what was left where.
        print("rig: interrupted", file=sys.stderr)
        return 130


def _main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except RigError as exc:
        print(f"rig {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # `rig ... | head` closed the pipe: not an error of the rig. Point stdout at
        # /dev/null so the interpreter's final flush does not complain either.
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141          # 128 + SIGPIPE, what a shell reports for the same


if __name__ == "__main__":
    sys.exit(main())
