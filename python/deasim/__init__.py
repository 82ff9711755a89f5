"""deasim: drive the ConstantForceDEA FMU (constant-force dielectric elastomer
actuator) through fmpy, with motion and voltage profiles as data."""

from deasim.runtime.actuator import Actuator, FMUError, Result
from deasim.runtime.resources import default_fmu_path, default_parameters_path
from deasim.runtime.profiles import MotionProfile, VoltageProfile

__all__ = [
    "Actuator",
    "FMUError",
    "MotionProfile",
    "Result",
    "VoltageProfile",
    "default_fmu_path",
    "default_parameters_path",
]
__version__ = "0.1.0"
