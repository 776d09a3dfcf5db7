"""Unit conversions at the schedule's edges (files and messages speak r/min): the rig's
one definition, `rig_nodes.units`."""

from rig_nodes.units import RAD_S_PER_RPM, rad_s_to_rpm, rpm_to_rad_s

__all__ = ["RAD_S_PER_RPM", "rad_s_to_rpm", "rpm_to_rad_s"]
