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


def _version() -> str:
    """The installed distribution's version (pyproject.toml is its one source)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("deasim")
    except PackageNotFoundError:  # imported from a source tree that was never installed
        return "0+unknown"


__version__ = _version()
