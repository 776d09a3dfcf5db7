"""``$(...)`` substitutions of the ros2 launch frontends, parsed and evaluated.

The grammar follows ``launch/frontend/grammar.lark``:

* a template is literal text with ``$(name arg arg ...)`` substitutions; a
  ``$`` not followed by ``(`` is literal, and a backslash makes the next
  character literal (``\\$(var x)`` stays as written);
* arguments are separated by single spaces and may themselves contain
  substitutions (``$(var $(var which))``); an argument in ``'...'`` or
  ``"..."`` may contain spaces and parentheses.

The substitutions a rig launch file needs are implemented (`SUPPORTED`); any
other name is an error naming it, so a file that `rig launch` accepts means
the same to ``ros2 launch``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from rig_nodes.errors import ConfigError

_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_-]*")


@dataclass(frozen=True)
class Substitution:
    name: str
    args: tuple[tuple[Part, ...], ...]    # each argument is itself a template


Part = str | Substitution


class SubstitutionSyntaxError(ValueError):
    """Malformed template; the message says what and at which character."""


@dataclass(frozen=True)
class SubstitutionContext:
    """What substitutions can see while a launch file is being read."""

    variables: Mapping[str, str]                 # launch arguments and `let`s in scope
    environ: Mapping[str, str]                   # for $(env) / $(optenv)
    launch_file: Path                            # absolute path of the file being read
    find_package_share: Callable[[str], Path]    # for $(find-pkg-share)


def parse_template(text: str) -> tuple[Part, ...]:
    """Split ``text`` into literal strings and `Substitution`s."""
    return _TemplateParser(text).template()


def has_substitutions(text: str) -> bool:
    return any(isinstance(p, Substitution) for p in parse_template(text))


def evaluate(parts: tuple[Part, ...], ctx: SubstitutionContext) -> str:
    """The text of a parsed template; an unknown or failing substitution raises ValueError."""
    return "".join(p if isinstance(p, str) else _evaluate_one(p, ctx) for p in parts)


def substitute(text: str, ctx: SubstitutionContext, where: str, field: str) -> str:
    """Parse and evaluate ``text``; errors name the place, the field and the text."""
    try:
        return evaluate(parse_template(text), ctx)
    except (SubstitutionSyntaxError, ValueError) as exc:
        raise ConfigError(f"{where}: {field} = {text!r}: {exc}") from None


# --- evaluation --------------------------------------------------------------------------

def _var(ctx: SubstitutionContext, args: list[str]) -> str:
    _arity("var", args, 1, 1)
    name = args[0]
    if name not in ctx.variables:
        known = ", ".join(sorted(ctx.variables)) or "none"
        raise ValueError(f"launch configuration {name!r} is not set (declare it with an `arg` "
                         f"or a `let` before this line; set here: {known})")
    return ctx.variables[name]


def _env(ctx: SubstitutionContext, args: list[str]) -> str:
    _arity("env", args, 1, 2)
    if args[0] in ctx.environ:
        return ctx.environ[args[0]]
    if len(args) == 2:
        return args[1]
    raise ValueError(f"environment variable {args[0]!r} is not set and $(env) got no default "
                     "(write $(env NAME default) or use $(optenv NAME))")


def _optenv(ctx: SubstitutionContext, args: list[str]) -> str:
    _arity("optenv", args, 1, 2)
    return ctx.environ.get(args[0], args[1] if len(args) == 2 else "")


def _find_pkg_share(ctx: SubstitutionContext, args: list[str]) -> str:
    _arity("find-pkg-share", args, 1, 1)
    return str(ctx.find_package_share(args[0]))


def _dirname(ctx: SubstitutionContext, args: list[str]) -> str:
    _arity("dirname", args, 0, 0)
    return str(ctx.launch_file.parent)


def _filename(ctx: SubstitutionContext, args: list[str]) -> str:
    _arity("filename", args, 0, 0)
    return str(ctx.launch_file)


SUPPORTED: dict[str, Callable[[SubstitutionContext, list[str]], str]] = {
    "var": _var, "env": _env, "optenv": _optenv, "find-pkg-share": _find_pkg_share,
    "dirname": _dirname, "filename": _filename,
}


def _evaluate_one(sub: Substitution, ctx: SubstitutionContext) -> str:
    handler = SUPPORTED.get(sub.name)
    if handler is None:
        raise ValueError(f"substitution $({sub.name}) is not supported by rig launch "
                         f"(supported: {', '.join(f'$({n})' for n in SUPPORTED)})")
    return handler(ctx, [evaluate(arg, ctx) for arg in sub.args])


def _arity(name: str, args: list[str], low: int, high: int) -> None:
    if not low <= len(args) <= high:
        want = f"{low}" if low == high else f"{low} to {high}"
        raise ValueError(f"$({name}) takes {want} argument(s), got {len(args)}: {args}")


# --- parsing -----------------------------------------------------------------------------

class _TemplateParser:
    def __init__(self, text: str):
        self.text = text
        self.i = 0

    def template(self) -> tuple[Part, ...]:
        return self._parts(stop=lambda c: False)

    def _parts(self, stop: Callable[[str], bool]) -> tuple[Part, ...]:
        """Literal text and substitutions up to (not including) a stop character."""
        parts: list[Part] = []
        buf: list[str] = []
        text = self.text
        while self.i < len(text):
            c = text[self.i]
            if stop(c):
                break
            if c == "\\" and self.i + 1 < len(text):
                buf.append(text[self.i + 1])
                self.i += 2
            elif text.startswith("$(", self.i):
                if buf:
                    parts.append("".join(buf))
                    buf = []
                parts.append(self._substitution())
            else:
                buf.append(c)
                self.i += 1
        if buf:
            parts.append("".join(buf))
        return tuple(parts)

    def _substitution(self) -> Substitution:
        start = self.i
        self.i += 2
        match = _IDENTIFIER.match(self.text, self.i)
        if not match:
            raise SubstitutionSyntaxError(
                f"'$(' at character {start + 1} must be followed by a substitution name")
        name = match.group(0)
        self.i = match.end()
        args: list[tuple[Part, ...]] = []
        while True:
            if self.i >= len(self.text):
                raise SubstitutionSyntaxError(f"'$({name}' at character {start + 1} is not "
                                              "closed with ')'")
            c = self.text[self.i]
            if c == ")":
                self.i += 1
                return Substitution(name, tuple(args))
            if c != " ":
                raise SubstitutionSyntaxError(
                    f"unexpected {c!r} at character {self.i + 1} in $({name} ...): arguments "
                    "are separated by single spaces")
            self.i += 1
            if self.i < len(self.text) and self.text[self.i] in " )":
                raise SubstitutionSyntaxError(
                    f"empty argument at character {self.i + 1} in $({name} ...)")
            args.append(self._argument())

    def _argument(self) -> tuple[Part, ...]:
        c = self.text[self.i]
        if c in "'\"":
            self.i += 1
            parts = self._parts(stop=lambda ch: ch == c)
            if self.i >= len(self.text):
                raise SubstitutionSyntaxError(f"quote {c} opened in a substitution argument "
                                              "is not closed")
            self.i += 1
            return parts
        return self._parts(stop=lambda ch: ch in " )")
