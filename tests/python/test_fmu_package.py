"""The FMU as a file: FMI 2.0 validity, self-containment, exports and the
model description against the contract."""

from __future__ import annotations

import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from deasim.runtime.resources import default_parameters, shipped_models

CONTRACT_INPUTS = {"V_B": "V", "x": "m", "v": "m/s", "a": "m/s2"}
CONTRACT_OUTPUTS = {"F_a": "N", "F_f": "N", "F_ve": "N", "F_em": "N", "F_s": "N", "q": "C", "V_DE": "V",
                    "i_B": "A", "C_DE": "F", "lambda": "1", "E_field": "V/m"}
PARAMETERS = default_parameters()
PARAM_UNITS = {"film.x_ref": "m", "film.y_ref": "m", "film.z_ref": "m", "film.lambda_p": "1", "film.eps_r": "1",
               "film.m_eq": "kg", "film.E_breakdown": "V/m", "elec.R_E": "Ohm", "elec.R_L": "Ohm",
               "ogden.mu1": "Pa", "ogden.mu2": "Pa", "ogden.alpha1": "1", "ogden.alpha2": "1",
               "prony.c1": "1", "prony.c2": "1", "prony.nu1": "1/s", "prony.nu2": "1/s", "frame.r_c": "m",
               "frame.r_r": "m", "frame.r_s0": "m", "frame.K1": "N.m/rad", "frame.K2": "N.m/rad",
               "frame.K3": "N.m/rad", "frame.m_s": "kg", "g": "m/s2"}

FMI2_FUNCTIONS = """fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative fmi2EnterEventMode
fmi2NewDiscreteStates fmi2EnterContinuousTimeMode fmi2CompletedIntegratorStep fmi2SetTime
fmi2SetContinuousStates fmi2GetDerivatives fmi2GetEventIndicators fmi2GetContinuousStates
fmi2GetNominalsOfContinuousStates fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep
fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus
fmi2GetStringStatus""".split()


@pytest.fixture(scope="module")
def xml_root(fmu_path) -> ET.Element:
    with zipfile.ZipFile(fmu_path) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def test_fmutool_check_is_clean(fmu_path):
    fmutool = shutil.which("fmutool", path=str(Path(sys.executable).parent))
    assert fmutool, "fmutool (fmu-manipulation-toolbox) is installed in the venv"
    out = subprocess.run([fmutool, "-input", str(fmu_path), "-check"], capture_output=True, text=True, timeout=120)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert "compliant with FMI-2.0" in text and "No semantic error" in text, text
    assert "ERROR" not in text, text


def test_archive_layout(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
    assert "modelDescription.xml" in names
    assert "binaries/linux64/ConstantForceDEA.so" in names


def test_variables_units_and_defaults_follow_the_contract(fmu_path):
    md = read_model_description(str(fmu_path))
    assert md.fmiVersion == "2.0" and md.variableNamingConvention == "structured"
    # one binary, both interfaces (as the contract says)
    assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier == "ConstantForceDEA"
    by_name = {v.name: v for v in md.modelVariables}
    units = {u.name for u in md.unitDefinitions}
    for name, unit in CONTRACT_INPUTS.items():
        v = by_name[name]
        assert (v.causality, v.variability, v.unit) == ("input", "continuous", unit), name
    assert float(by_name["x"].start) == 0.014 and float(by_name["V_B"].start) == 0.0
    for name, unit in CONTRACT_OUTPUTS.items():
        assert (by_name[name].causality, by_name[name].unit) == ("output", unit), name
    for name, value in PARAMETERS.items():
        v = by_name[name]
        assert (v.causality, v.variability) == ("parameter", "fixed"), name
        if v.type == "Boolean":
            assert v.start in (value, str(value).lower()), name
        else:
            assert float(v.start) == pytest.approx(value, rel=1e-15), name
            assert v.unit == PARAM_UNITS[name], name
    for v in md.modelVariables:
        if v.type == "Real":
            assert v.unit in units, f"{v.name}: unit {v.unit!r} not in UnitDefinitions"
            assert v.declaredType is not None, v.name
    for u in md.unitDefinitions:
        assert u.baseUnit is not None, u.name


def test_capabilities_and_default_experiment(fmu_path):
    md = read_model_description(str(fmu_path))
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    de = md.defaultExperiment
    assert None not in (de.startTime, de.stopTime, de.stepSize, de.tolerance)
    assert {"logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logAll"} <= {c.name for c in md.logCategories}


def test_model_structure_lists_exactly_the_inputs_each_output_depends_on(xml_root):
    variables = xml_root.find("ModelVariables").findall("ScalarVariable")
    name_of = {i + 1: v.get("name") for i, v in enumerate(variables)}
    outputs = [v.get("name") for v in variables if v.get("causality") == "output"]
    inputs = {v.get("name") for v in variables if v.get("causality") == "input"}
    deps = {}
    for u in xml_root.find("ModelStructure/Outputs"):
        # the inputs an output depends on (Model Exchange adds the states, checked in test_one_core_four_interfaces.py)
        deps[name_of[int(u.get("index"))]] = {name_of[int(i)] for i in u.get("dependencies", "").split()} & inputs
    assert list(deps) == outputs
    # q: the charge is a state in every interface (Model Exchange's state.q,
    # Co-Simulation's solver state): no input moves it at an instant
    expected = {"F_s": {"x", "a"}, "F_a": {"x", "a"}, "F_ve": {"x"}, "F_em": {"x"}, "F_f": {"x"}, "q": set(),
                "i_B": {"V_B", "x"}, "V_DE": {"x"}, "C_DE": {"x"}, "lambda": {"x"}, "E_field": {"x"},
                "E_B": set(), "W_em": set(), "P_B": {"V_B", "x"}}
    for name, want in expected.items():
        assert deps[name] == want, name
    for name in ("F_a", "F_f", "F_ve", "F_em", "F_s"):
        assert "V_B" not in deps[name]
    initial = [name_of[int(u.get("index"))] for u in xml_root.find("ModelStructure/InitialUnknowns")]
    assert [n for n in initial if n in outputs] == outputs


@pytest.mark.parametrize("model", shipped_models())
@pytest.mark.parametrize("suffix", ["", "-fmi3"])
def test_every_fmu_carries_its_documentation_and_licences(model, suffix):
    """documentation/index.html, generated from the variable table, names
    every variable of the model description; documentation/licenses/ holds
    ours and SUNDIALS' (both BSD-3-Clause), whose code the binaries contain."""
    import html
    import zipfile

    from fmpy import read_model_description

    from deasim.runtime.resources import data_dir

    path = data_dir() / f"{model}{suffix}.fmu"
    md = read_model_description(str(path))
    with zipfile.ZipFile(path) as z:
        page = html.unescape(z.read("documentation/index.html").decode())
        ours = z.read("documentation/licenses/LICENSE.txt").decode()
        sundials = z.read("documentation/licenses/SUNDIALS-LICENSE.txt").decode()
    for v in md.modelVariables:
        if v.name != "time":
            assert f"<td>{v.name}</td>" in page, v.name
    assert "BSD 3-Clause" in ours or "Redistribution and use" in ours
    assert "SUNDIALS" in sundials.upper() or "Lawrence Livermore" in sundials
