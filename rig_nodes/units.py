"""The rig's unit conversions, defined once (SI inside; r/min and µm where people read).

Speeds: rad/s inside, r/min in files, messages for people and reports. Shaft
order frequencies: Hz = harmonic × r/min / 60. Amplitudes: m inside the
model, µm on the probes (0-pk unless a name says pk-pk: pk-pk = 2 × 0-pk for
a sinusoid). Angles: rad inside, degrees for phases people read.
"""

from __future__ import annotations

import math

#: rad/s per r/min: one revolution is 2π rad, one minute is 60 s.
RAD_S_PER_RPM = 2.0 * math.pi / 60.0
#: r/min per rad/s (the inverse, as its own constant: multiplying is what callers do).
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
#: Hz (revolutions per second) per r/min.
HZ_PER_RPM = 1.0 / 60.0
#: µm per m, and m per µm.
UM_PER_M = 1.0e6
M_PER_UM = 1.0e-6
#: pk-pk per 0-pk amplitude of a sinusoid.
PKPK_PER_0PK = 2.0


def rpm_to_rad_s(rpm: float) -> float:
    return rpm * RAD_S_PER_RPM


def rad_s_to_rpm(rad_s: float) -> float:
    return rad_s / RAD_S_PER_RPM


def rpm_to_hz(rpm: float) -> float:
    return rpm * HZ_PER_RPM
