"""Shock physics from an equation of state: principal Hugoniots, isentropes and release paths.

Pure numpy on top of the EoS objects :func:`eostool.material` returns; no files, no command line.
"""

from eostool.shock.curve import ShockCurve
from eostool.shock.hugoniot import hugoniot
from eostool.shock.isentrope import isentrope

__all__ = ["ShockCurve", "hugoniot", "isentrope"]
