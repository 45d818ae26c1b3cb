"""Model predictive controllers of the thesis: efficient (§2.3) and integral action (§2.4).

Arrays in, arrays out: the controllers know nothing of JSBSim or of the testbed.
"""

from controllers.mpc.constraints import ActuatorLimits, EfficientConstraints, IntegralConstraints
from controllers.mpc.efficient import EfficientMPC
from controllers.mpc.integral import IntegralMPC
from controllers.mpc.step import StepInfo, StepMode

__all__ = [
    "ActuatorLimits",
    "EfficientConstraints",
    "EfficientMPC",
    "IntegralConstraints",
    "IntegralMPC",
    "StepInfo",
    "StepMode",
]
