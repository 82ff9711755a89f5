"""Where the FMUs and the default parameters come from.

The package carries them as data (``deasim/data/``): ``./build.sh`` copies
every FMU it builds there and into the wheel, and ``parameters.json`` (the
contract's defaults) is committed there. A user's own FMU file takes
precedence: the ``fmu=`` argument (``--fmu``), then ``$DEASIM_FMU``.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from fmpy import read_model_description

POSITION_MODEL = "ConstantForceDEA"
LOAD_MODEL = "ConstantForceDEA_Load"
SPRING_MODEL = "LoadSpringDamper"  # a second FMU for co-simulation with the load FMU
ENV_FMU = "DEASIM_FMU"
ENV_LOAD_FMU = "DEASIM_LOAD_FMU"
ENV_OF = {POSITION_MODEL: ENV_FMU, LOAD_MODEL: ENV_LOAD_FMU}


class FMUNotFound(FileNotFoundError):
    """No FMU file where one was asked for, with where it was looked for."""


class ForeignFMU(ValueError):
    """A file that is not the FMU the caller needs (another model, another
    FMI version, not an FMU at all)."""


def data_dir() -> Path:
    """The package's data folder (in a wheel install: site-packages/deasim/data)."""
    return Path(str(resources.files("deasim") / "data"))


def shipped_models() -> tuple[str, ...]:
    """The FMUs the package ships, from the project's one list of models
    (fmu_src/models.txt, which ./build.sh copies into the package's data)."""
    listing = data_dir() / "models.txt"
    if not listing.exists():
        return ()
    lines = (line.split() for line in listing.read_text(encoding="utf-8").splitlines())
    return tuple(fields[0] for fields in lines if fields and not fields[0].startswith("#"))


def packaged_fmu(model: str = POSITION_MODEL, fmi: int = 2) -> Path:
    """The FMU of that model and FMI version shipped with the package."""
    models = shipped_models()
    if models and model not in models:
        raise ValueError(f"unknown model {model!r}; the package ships {', '.join(models)}")
    if fmi not in (2, 3):
        raise ValueError(f"fmi = {fmi!r}: FMI versions 2 and 3 are built")
    path = data_dir() / (f"{model}.fmu" if fmi == 2 else f"{model}-fmi3.fmu")
    if not path.exists():
        raise FMUNotFound(f"{path} is missing: the package was installed without its FMUs "
                          "(run ./build.sh in a checkout, or install the wheel build/dist/deasim-*.whl)")
    return path


def fmu_path(fmu: str | Path | None = None, model: str = POSITION_MODEL, fmi: int | None = None) -> Path:
    """The FMU a run uses: `fmu` if given, else $DEASIM_FMU (the
    position-driven model) or $DEASIM_LOAD_FMU (the load-driving one), else
    the packaged one of the FMI version asked for (2 by default). The file is
    checked to be that model; an explicit file's FMI version must match `fmi`
    when both are given."""
    source = "the fmu argument"
    env = ENV_OF.get(model)
    if fmu is None and env and os.environ.get(env):
        fmu, source = os.environ[env], f"${env}"
    if fmu is None:
        return check_fmu(packaged_fmu(model, fmi or 2), model, fmi)
    path = Path(fmu)
    if not path.is_file():
        raise FMUNotFound(f"FMU {path} (from {source}) does not exist")
    return check_fmu(path, model, fmi)


def check_fmu(path: Path, model: str, fmi: int | None = None) -> Path:
    """`path` if it is an FMU of `model` (and of FMI version `fmi`), else a ForeignFMU naming what it is."""
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises plain Exceptions for a bad zip or XML
        raise ForeignFMU(f"{path} is not a readable FMU: {exc}") from None
    idents = {i.modelIdentifier for i in (md.coSimulation, md.modelExchange) if i is not None}
    if model not in idents:
        found = ", ".join(sorted(idents)) or "none"
        raise ForeignFMU(f"{path} is not a {model} FMU (its modelIdentifier is {found}; "
                         f"this needs {model}.fmu or {model}-fmi3.fmu)")
    version = int(md.fmiVersion.split(".")[0])
    if fmi is not None and version != fmi:
        raise ForeignFMU(f"{path} is FMI {md.fmiVersion}, but FMI {fmi} was asked for")
    return path


def default_parameters_path() -> Path:
    """parameters.json of the contract: the defaults every FMU is built with."""
    return data_dir() / "parameters.json"


def default_fmu_path() -> Path:
    """The position-driven FMI 2 FMU a run uses by default ($DEASIM_FMU or the packaged one)."""
    return fmu_path()


def default_parameters() -> dict[str, object]:
    """The contract's default values by parameter name (parameters.json's "values")."""
    import json

    return dict(json.loads(default_parameters_path().read_text())["values"])


def reference_dir() -> Path:
    """The committed reference results of the named scenarios (`deasim reference`)."""
    return data_dir() / "reference"
