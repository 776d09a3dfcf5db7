"""Order specifications: which line of which shaft (or of both) a tracker follows.

An order is a linear combination of the two shaft angles,

    theta(t) = a * Psi_LP(t) + b * Psi_HP(t),   frequency f = (a Omega_LP + b Omega_HP) / 2 pi,

written as text in one syntax, read by `parse_order` only:

* ``n x SHAFT``: a harmonic or sub-harmonic of one shaft, n a positive rational
  (``1xLP``, ``2xHP``, ``0.5xLP``, ``1/3xHP``, ``1.5xLP``); numerator at most
  `MAX_NUMERATOR`, denominator at most `MAX_DENOMINATOR` (a decimal is read
  exactly: ``0.25`` is 1/4, ``0.333`` is refused: write ``1/3``);
* ``a x LP +/- b x HP`` in either order: a combination of both shafts with
  non-zero integer coefficients (``1xHP-1xLP``, ``2xLP+1xHP``, ``-1xLP+2xHP``),
  |a|, |b| at most `MAX_NUMERATOR`.

Spaces are ignored and ``x``/``X`` and shaft case do not matter.  Shaft names
are the JointState names of docs/conventions.md: ``lp`` and ``hp``.  A list holds
at most `MAX_ORDERS` orders (the joint estimator's cost grows with the square of
the count), each line once.

Backward-turning combinations.  A combination's frequency may be negative (``1xLP-1xHP``
while HP turns faster): its carrier turns backward.  A probe signal is real, so
that line sits at |f| and ``Re(A e^{i theta}) = Re(conj(A) e^{-i theta})``: the
tracker follows the forward-turning carrier ``sign(f) theta`` and reports the
line frequency |f|, so the phase is always the phase of a forward-turning
carrier and ``1xLP-1xHP`` and ``1xHP-1xLP`` are the same line (listing both is
refused).  Where f changes sign it passes through zero, where no order is
estimated (bandwidth.min_order_frequency), so the switch is never inside an
estimate.  A combination with both coefficients negative is the same line as
its negation and is stored so (``-1xLP-1xHP`` is ``1xLP+1xHP``).

Speed axis.  The Bode data of an order are drawn against one shaft's speed: the
order's own shaft, and for a combination the LP shaft (the schedules drive LP;
`Order.shaft`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from rig_nodes.errors import RigError

SHAFTS: tuple[str, ...] = ("lp", "hp")
MAX_NUMERATOR = 64          # the highest harmonic (and |coefficient| of a combination)
MAX_DENOMINATOR = 16        # the deepest sub-harmonic: 1/16 x
MAX_ORDERS = 16             # orders tracked jointly
MAX_SPEC_CHARS = 40         # longest order text looked at

ALLOWED = (f"n x SHAFT with n a positive rational (1xLP, 2xHP, 0.5xLP, 1/3xHP; numerator "
           f"<= {MAX_NUMERATOR}, denominator <= {MAX_DENOMINATOR}) or a combination "
           f"a xLP +/- b xHP with non-zero integers |a|, |b| <= {MAX_NUMERATOR} "
           "(1xHP-1xLP, 2xLP+1xHP); SHAFT one of LP, HP")

_NUMBER = r"\d+(?:\.\d+|/\d+)?"
_TERM = re.compile(rf"([+-]?)({_NUMBER})[xX]([A-Za-z]+)")


def _fraction(value: Any) -> Fraction:
    if isinstance(value, Fraction):
        return value
    if isinstance(value, bool):
        raise TypeError("bool")
    if isinstance(value, (int, str)):
        return Fraction(value)
    if isinstance(value, float) and math.isfinite(value):
        return Fraction(value).limit_denominator(10 * MAX_DENOMINATOR)
    raise TypeError(type(value).__name__)


@dataclass(frozen=True, order=True, init=False)
class Order:
    """The line ``theta = lp * Psi_LP + hp * Psi_HP`` (coefficients `Fraction`).

    ``Order(lp=1)`` is 1xLP, ``Order(lp=-1, hp=1)`` is 1xHP-1xLP; ``Order("hp", 2)``
    (a shaft and a harmonic) is 2xHP."""

    lp: Fraction
    hp: Fraction

    def __init__(self, lp: Any = 0, hp: Any = 0):
        if isinstance(lp, str):                # Order("lp", 2): shaft and harmonic
            shaft, n = lp.lower(), _fraction(hp)
            if shaft not in SHAFTS:
                raise RigError(f"order shaft = {lp!r}: must be one of {', '.join(SHAFTS)}")
            lp, hp = (n, Fraction(0)) if shaft == "lp" else (Fraction(0), n)
        object.__setattr__(self, "lp", _fraction(lp))
        object.__setattr__(self, "hp", _fraction(hp))

    # -- what it is ---------------------------------------------------------------------
    @property
    def coefficients(self) -> dict[str, Fraction]:
        """Non-zero coefficients by shaft, in `SHAFTS` order."""
        return {s: c for s, c in (("lp", self.lp), ("hp", self.hp)) if c != 0}

    def coefficient(self, shaft: str) -> Fraction:
        return self.lp if shaft == "lp" else self.hp

    @property
    def is_combination(self) -> bool:
        return self.lp != 0 and self.hp != 0

    @property
    def shafts(self) -> tuple[str, ...]:
        return tuple(self.coefficients)

    @property
    def shaft(self) -> str:
        """The shaft whose speed the order's Bode data are drawn against (module doc)."""
        return "hp" if self.lp == 0 else "lp"

    @property
    def harmonic(self) -> Fraction | None:
        """n of a one-shaft order n x SHAFT (1 for 1xLP); None for a combination."""
        return None if self.is_combination else self.coefficient(self.shaft)

    @property
    def max_multiple(self) -> float:
        """|a| + |b|: the order's frequency is at most this x the faster shaft's."""
        return float(abs(self.lp) + abs(self.hp))

    @property
    def line(self) -> Order:
        """The order with its sign fixed (first non-zero coefficient positive): o and -o
        are one line of a real signal (module doc)."""
        first = self.lp if self.lp != 0 else self.hp
        return self if first > 0 else Order(-self.lp, -self.hp)

    def frequency_hz(self, omega_lp: Any, omega_hp: Any) -> Any:
        """Signed f = (a Omega_LP + b Omega_HP) / 2 pi from speeds in rad/s."""
        return (float(self.lp) * omega_lp + float(self.hp) * omega_hp) / (2.0 * math.pi)

    @property
    def name(self) -> str:
        if not self.is_combination:
            return f"{_number(self.coefficient(self.shaft))}x{self.shaft.upper()}"
        terms = [(self.lp, "LP"), (self.hp, "HP")]
        if self.lp < 0 < self.hp:
            terms.reverse()                    # 1xHP-1xLP rather than -1xLP+1xHP
        text = ""
        for c, shaft in terms:
            sign = "-" if c < 0 else ("+" if text else "")
            text += f"{sign}{_number(abs(c))}x{shaft}"
        return text

    def __str__(self) -> str:
        return self.name

    def __repr__(self) -> str:
        return f"Order({self.name!r})"


def _number(c: Fraction) -> str:
    """1 -> '1', 1/2 -> '0.5', 5/4 -> '1.25', 1/3 -> '1/3' (read back exactly)."""
    if c.denominator == 1:
        return str(c.numerator)
    d = c.denominator
    while d % 2 == 0:
        d //= 2
    while d % 5 == 0:
        d //= 5
    if d == 1:
        return format(float(c), "g")          # a denominator 2^i 5^j is a short decimal
    return f"{c.numerator}/{c.denominator}"


DEFAULT_ORDERS: tuple[Order, ...] = (
    Order("lp", 1), Order("hp", 1), Order("lp", 2), Order("hp", 2))


def _check_coefficient(where: str, spec: Any, c: Fraction, integer: bool) -> None:
    if integer and c.denominator != 1:
        raise RigError(f"{where} = {spec!r}: coefficient {_number(c)} of a combination must "
                       f"be an integer; must be {ALLOWED}")
    if c.denominator > MAX_DENOMINATOR:
        raise RigError(f"{where} = {spec!r}: denominator {c.denominator} above "
                       f"{MAX_DENOMINATOR} (write 1/3, not 0.333); must be {ALLOWED}")
    if abs(c.numerator) > MAX_NUMERATOR:
        raise RigError(f"{where} = {spec!r}: numerator {abs(c.numerator)} above "
                       f"{MAX_NUMERATOR}; must be {ALLOWED}")


def _parse_text(spec: str, where: str) -> Order:
    if len(spec) > MAX_SPEC_CHARS:
        raise RigError(f"{where} = {spec[:MAX_SPEC_CHARS]!r}...: longer than "
                       f"{MAX_SPEC_CHARS} characters; must be {ALLOWED}")
    text = re.sub(r"\s+", "", spec)
    terms: list[re.Match[str]] = []
    pos = 0
    while pos < len(text):
        m = _TERM.match(text, pos)
        if not m or (terms and not m.group(1)):
            raise RigError(f"{where} = {spec!r}: not an order; must be {ALLOWED}")
        terms.append(m)
        pos = m.end()
    if not terms:
        raise RigError(f"{where} = {spec!r}: empty; must be {ALLOWED}")
    if len(terms) > 2:
        raise RigError(f"{where} = {spec!r}: {len(terms)} terms; at most one per shaft; "
                       f"must be {ALLOWED}")
    coef: dict[str, Fraction] = {}
    for m in terms:
        shaft = m.group(3).lower()
        if shaft not in SHAFTS:
            raise RigError(f"{where} = {spec!r}: unknown shaft {m.group(3)!r}; must be "
                           f"{ALLOWED}")
        if shaft in coef:
            raise RigError(f"{where} = {spec!r}: shaft {shaft.upper()} twice; add the "
                           f"coefficients; must be {ALLOWED}")
        try:
            value = Fraction(m.group(2))
        except ZeroDivisionError:
            raise RigError(f"{where} = {spec!r}: division by zero; must be {ALLOWED}") from None
        if value == 0:
            raise RigError(f"{where} = {spec!r}: coefficient 0; must be {ALLOWED}")
        coef[shaft] = -value if m.group(1) == "-" else value
    return _checked(spec, where, coef.get("lp", Fraction(0)), coef.get("hp", Fraction(0)))


def _checked(spec: Any, where: str, lp: Fraction, hp: Fraction) -> Order:
    if lp == 0 and hp == 0:
        raise RigError(f"{where} = {spec!r}: coefficient 0; must be {ALLOWED}")
    combination = lp != 0 and hp != 0
    if not combination and (lp < 0 or hp < 0):
        raise RigError(f"{where} = {spec!r}: negative; n must be positive; must be {ALLOWED}")
    for c in (lp, hp):
        if c != 0:
            _check_coefficient(where, spec, c, combination)
    if lp < 0 and hp < 0:
        lp, hp = -lp, -hp                     # the same line (module doc)
    return Order(lp, hp)


def parse_order(spec: Any, where: str = "orders") -> Order:
    """One order from a name (module doc), a (shaft, harmonic) pair or an `Order`."""
    if isinstance(spec, Order):
        return _checked(spec, where, spec.lp, spec.hp)
    if isinstance(spec, str):
        return _parse_text(spec, where)
    if isinstance(spec, (tuple, list)) and len(spec) == 2:
        shaft, n = spec
        if not isinstance(shaft, str) or shaft.lower() not in SHAFTS:
            raise RigError(f"{where} = {spec!r}: unknown shaft; must be {ALLOWED}")
        if isinstance(n, bool) or not isinstance(n, (int, Fraction)):
            raise RigError(f"{where} = {spec!r}: bad harmonic; must be {ALLOWED}")
        n = Fraction(n)
        return _checked(spec, where, n if shaft.lower() == "lp" else Fraction(0),
                        n if shaft.lower() == "hp" else Fraction(0))
    raise RigError(f"{where} = {spec!r}: must be {ALLOWED}")


def parse_orders(specs: Iterable[Any] | None, where: str = "orders") -> tuple[Order, ...]:
    """A non-empty list of at most `MAX_ORDERS` distinct lines (None: `DEFAULT_ORDERS`)."""
    if specs is None:
        return DEFAULT_ORDERS
    if isinstance(specs, (str, Order)):
        specs = [specs]
    try:
        items = list(specs)
    except TypeError:
        raise RigError(f"{where} = {specs!r}: must be a list of orders: {ALLOWED}") from None
    if not items:
        raise RigError(f"{where} = []: must list at least one order")
    if len(items) > MAX_ORDERS:
        raise RigError(f"{where}: {len(items)} orders; at most {MAX_ORDERS} are tracked "
                       "jointly")
    orders = tuple(parse_order(s, f"{where}[{i}]") for i, s in enumerate(items))
    seen: dict[Order, Order] = {}
    for o in orders:
        if o.line in seen:
            first = seen[o.line]
            same = "is listed twice" if first == o else f"is the line of {first.name} " \
                "(o and -o are one line of a real signal)"
            raise RigError(f"{where} = {[x.name for x in orders]!r}: order {o.name} {same}; "
                           "each order once")
        seen[o.line] = o
    return orders


def shafts_of(orders: Iterable[Order]) -> tuple[str, ...]:
    """The shafts the orders need angles for, in `SHAFTS` order."""
    used = {s for o in orders for s in o.shafts}
    return tuple(s for s in SHAFTS if s in used)


def coefficient_matrix(orders: Sequence[Order], shafts: Sequence[str]):
    """(K, S) float array: row k holds order k's coefficient of each shaft."""
    import numpy as np
    return np.array([[float(o.coefficient(s)) for s in shafts] for o in orders], dtype=float)


# -- coincidence under a speed law ------------------------------------------------------------
def coincidence_ratios(a: Order, b: Order) -> tuple[Fraction, ...]:
    """HP/LP speed ratios rho > 0 at which the lines of `a` and `b` coincide: |f_a| = |f_b|
    with Omega_HP = rho Omega_LP, i.e. (a - s b) . (1, rho) = 0 for s = +1 or -1.
    Empty when they never do (two distinct one-shaft orders of the same shaft)."""
    out = set()
    for s in (1, -1):
        d_lp, d_hp = a.lp - s * b.lp, a.hp - s * b.hp
        if d_hp != 0:
            rho = -d_lp / d_hp
            if rho > 0:
                out.add(rho)
    return tuple(sorted(out))


def coincident_pairs(orders: Sequence[Order], hp_lp_ratio: Any,
                     rel_tol: float = 1e-9) -> list[tuple[int, int]]:
    """Index pairs (i < j) of orders whose lines coincide when HP = ratio x LP."""
    rho = float(hp_lp_ratio)
    pairs = []
    for i, a in enumerate(orders):
        for j in range(i + 1, len(orders)):
            fa = abs(float(a.lp) + float(a.hp) * rho)
            fb = abs(float(orders[j].lp) + float(orders[j].hp) * rho)
            if abs(fa - fb) <= rel_tol * max(fa, fb, 1.0):
                pairs.append((i, j))
    return pairs
