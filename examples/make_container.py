"""Builds dist/ClosedLoopLqrFlexible.fmu: a container FMU (fmpy.container_fmu) of
HypersonicVehicle + LqrFlexible in closed loop, exposing the plant's 11 states and the control.

Internal step 5 ms (fixedInternalStepSize, required by fmpy's container runtime). The flight
condition and perturbation are container parameters mapped to the plant (defaults Ma 8, 26 km,
dv0 = +10 m/s, dalpha0 = +0.01 rad) and to the controller's design point (mach0, h0).
fmpy 0.3.32 writes FMI 2 connection types as "Real", which its own runtime rejects: the
connectors are passed as Float64 copies (FMI.md).

The container carries its own FMI-LS-REF files (add_ls_ref; docs/fmi-ls-ref.md): its default
parameters, a 1 s smoke test of the closed loop and its reference, made by the library
(`waverider simulate --plant flexible --controller flexible --ordering jacobi --first-input trim`,
the convention of fmpy's container runtime), and documentation/fmi-ls-ref.html.

usage: python examples/make_container.py [dist]
"""
import csv
import io
import subprocess
import sys
import tempfile
import zipfile
from xml.sax.saxutils import quoteattr
from pathlib import Path
from typing import Optional

import attrs
from fmpy import read_model_description
from fmpy.container_fmu import Configuration
from fmpy.container_fmu.cli import create_container_fmu
from fmpy.container_fmu.config import Component, Connection
from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown

from waverider import fmu as fmu_loop  # the nominal scenario, from the library

STATES, INPUTS = fmu_loop.STATES, fmu_loop.INPUTS
GUID = "{5d2b8e61-7a4c-4f1e-b3d9-0c6a2f8e4b37}"


def main(dist: str | Path) -> None:
    dist = Path(dist)
    plant_md = read_model_description(str(dist / "HypersonicVehicle.fmu"))
    ctrl_md = read_model_description(str(dist / "LqrFlexible.fmu"))
    plant = Component(name="plant", filename=dist / "HypersonicVehicle.fmu", modelDescription=plant_md)
    ctrl = Component(name="controller", filename=dist / "LqrFlexible.fmu", modelDescription=ctrl_md)
    pv = {v.name: v for v in plant_md.modelVariables}
    cv = {v.name: v for v in ctrl_md.modelVariables}

    def f64(v: ModelVariable) -> ModelVariable:
        return attrs.evolve(v, type="Float64")

    connections = [Connection(startElement=plant, startConnectors=[f64(pv[n])], endElement=ctrl, endConnectors=[f64(cv[n])])
                   for n in STATES]
    connections += [Connection(startElement=ctrl, startConnectors=[f64(cv[n])], endElement=plant, endConnectors=[f64(pv[n])])
                    for n in INPUTS]

    variables: list[ModelVariable] = []
    mappings: dict[ModelVariable, list[tuple[Component, ModelVariable]]] = {}

    def var(name: str, causality: str, variability: str, description: str, maps: list[tuple[Component, ModelVariable]],
            start: Optional[float] = None, unit: Optional[str] = None, initial: Optional[str] = None) -> ModelVariable:
        v = ModelVariable(name=name, type="Real", causality=causality, variability=variability, description=description,
                          initial=initial)
        v.start = None if start is None else str(start)
        v.unit = unit
        variables.append(v)
        mappings[v] = maps
        return v

    for n in STATES:
        var(n, "output", "continuous", f"plant state {n}", [(plant, pv[n])], unit=pv[n].unit)
    for n in INPUTS:
        var(n, "output", "continuous", f"control {n} (controller output)", [(ctrl, cv[n])], unit=cv[n].unit)
    start = fmu_loop.nominal_start_values()  # the library's nominal scenario
    for name, maps in [
        ("mach0", [(plant, pv["mach0"]), (ctrl, cv["mach0"])]),
        ("h0", [(plant, pv["h0"]), (ctrl, cv["h0"])]),
        ("dv0", [(plant, pv["dv0"])]),
        ("dalpha0", [(plant, pv["dalpha0"])]),
    ]:
        var(name, "parameter", "fixed", f"closed-loop parameter {name}", maps, start=start[name], initial="exact")

    md = ModelDescription(fmiVersion="2.0", modelName="ClosedLoopLqrFlexible", instantiationToken=GUID,
                          description="HypersonicVehicle + LqrFlexible closed loop (container FMU, 5 ms internal step)",
                          generationTool="waverider examples/make_container.py (fmpy container_fmu)",
                          variableNamingConvention="structured")
    md.coSimulation = CoSimulation(modelIdentifier="container_fmu", fixedInternalStepSize=0.005)
    md.defaultExperiment = DefaultExperiment(startTime="0.0", stopTime="30.0", stepSize="0.005")
    # fmpy's container runtime reserves value reference 0 for time: the first variable is the
    # independent variable, and the mapped variables follow from value reference 1 on.
    time = ModelVariable(name="time", type="Real", causality="independent", variability="continuous",
                         description="simulation time")
    md.unitDefinitions = plant_md.unitDefinitions
    md.modelVariables = [time] + variables
    outputs = [(i + 1, v) for i, v in enumerate(md.modelVariables) if v.causality == "output"]
    md.outputs = [Unknown(index=i, variable=v) for i, v in outputs]
    md.initialUnknowns = [Unknown(index=i, variable=v) for i, v in outputs]
    config = Configuration(parallelDoStep=False, modelDescription=md, components=[plant, ctrl],
                           connections=connections, variableMappings=mappings)
    out = dist / "ClosedLoopLqrFlexible.fmu"
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "container").mkdir()  # create_container_fmu empties it first
        create_container_fmu(config, Path(tmp) / "container", out)
    add_ls_ref(out, {v.name: float(v.start) for v in variables if v.causality == "parameter" and v.start is not None})
    print("wrote", out)


LS_REF = "extra/org.fmi-standard.fmi-ls-ref"
SMOKE_STOP = 1.0
# The container replays the native loop to 5.4e-20 of the scale (tests/python/test_cosim.py); 1e-7
# of the nominal (1: the container declares none) lets a host print 12 digits (h ~ 26000 m: 5e-8,
# OMSimulator's CSV: test_ls_ref.py).
SMOKE_TOLERANCE = 1e-7


def reference_run(parameters: dict[str, float]) -> str:
    """The smoke test's reference: the library's closed loop (the CLI), the states and the control."""
    exe = Path(__file__).resolve().parents[1] / "target" / "release" / "waverider"
    with tempfile.TemporaryDirectory() as tmp:
        csv_path = Path(tmp) / "ref.csv"
        subprocess.run([str(exe), "simulate", "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi",
                        "--first-input", "trim", "--mach", repr(parameters["mach0"]), "--altitude", repr(parameters["h0"]),
                        "--dv0", repr(parameters["dv0"]), "--dalpha0", repr(parameters["dalpha0"]),
                        "--duration", repr(SMOKE_STOP), "--csv", str(csv_path), "--json"],
                       check=True, capture_output=True)
        rows = list(csv.DictReader(io.StringIO(csv_path.read_text())))
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    names = ["time", *STATES, *INPUTS]
    w.writerow(names)
    for r in rows:
        w.writerow([r[n] for n in names])
    return out.getvalue()


def add_ls_ref(fmu: Path, parameters: dict[str, float]) -> None:
    """The container's FMI-LS-REF files (the form of fmu-build/src/ls_ref.rs): default.ssv, the
    smoke test (key,value), its reference, the manifest and documentation/fmi-ls-ref.html."""
    ssv = ['<?xml version="1.0" encoding="UTF-8"?>',
           '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" '
           'name="default" description="ClosedLoopLqrFlexible\'s default parameters (every parameter\'s start value in '
           'modelDescription.xml)">', "  <ssv:Parameters>"]
    ssv += [f'    <ssv:Parameter name="{n}"><ssv:Real value="{v!r}"/></ssv:Parameter>' for n, v in parameters.items()]
    ssv += ["  </ssv:Parameters>", "</ssv:ParameterSet>", ""]
    experiment = (f"key,value\nfmiType,CoSimulation\nstartTime,0.0\nstopTime,{SMOKE_STOP!r}\nstepSize,0.005\n"
                  f"parameterSet,default.ssv\nreference,smoke-test_ref.csv\ntolerance,{SMOKE_TOLERANCE:e}\n")
    made_by = ("waverider simulate --plant flexible --controller flexible --ordering jacobi --first-input trim "
               "at the parameter set (examples/make_container.py)")

    def related(type_: str, source: str, role: str, description: str, label: bool = True) -> str:
        lab = ('\n    <Label name="experiment:smoke-test" description="a file of the experiment smoke-test.csv"/>\n  '
               if label else "")
        end = f">{lab}</Related>" if label else "/>"
        return f'  <Related type="{type_}" source="{source}" role="{role}" description={quoteattr(description)}{end}'

    manifest = "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<fmiReferences xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest" fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" '
        'fmi-ls:fmi-ls-version="1.0.0-alpha.1" fmi-ls:fmi-ls-description="Layered Standard providing information on related '
        'files included in an FMU.">',
        '  <Related type="application/x-ssp-parameter-set" source="default.ssv" role="parameter" description="the '
        'container\'s default parameters (every parameter\'s start value in modelDescription.xml)">\n    <Label '
        'name="variant:default" description="the FMU\'s start values"/>\n  </Related>',
        related("text/csv", "smoke-test.csv", "experiment/smoke-test",
                f"smoke-test: the closed loop for {SMOKE_STOP} s from the regulator scenario's start (Co-Simulation, "
                "0.005 s; key,value form, documentation/fmi-ls-ref.html)"),
        related("text/csv", "smoke-test_ref.csv", "result",
                f"the reference result of the experiment smoke-test, made by the library ({made_by}); a host matches it "
                f"when |y - y_ref| <= {SMOKE_TOLERANCE:e} x the variable's nominal (1 where none) at every row"),
        related("text/html", "../../documentation/fmi-ls-ref.html", "document",
                "what these files are and how a host replays the experiments", label=False),
        "</fmiReferences>", ""])
    html = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ClosedLoopLqrFlexible: FMI-LS-REF</title></head>"
            "<body>\n<h1>Reference files (FMI-LS-REF 1.0.0-alpha.1)</h1>\n<p>In <code>extra/org.fmi-standard.fmi-ls-ref/"
            "</code>: <code>default.ssv</code> (the parameters' start values), the experiment <code>smoke-test.csv</code> "
            "(two columns <code>key,value</code>: fmiType, startTime, stopTime, stepSize, parameterSet, reference, "
            f"tolerance) and its reference <code>smoke-test_ref.csv</code>, made by {made_by}. A host runs the FMU in "
            f"Co-Simulation from startTime to stopTime at stepSize with the set's values as start values (no inputs) and "
            f"matches when |y - y_ref| &lt;= {SMOKE_TOLERANCE:e} at every reference row. waverider's docs/fmi-ls-ref.md "
            "describes the form.</p>\n</body></html>\n")
    index = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ClosedLoopLqrFlexible</title></head><body>\n"
             "<h1>ClosedLoopLqrFlexible</h1>\n<p>HypersonicVehicle + LqrFlexible in closed loop (fmpy container FMU, 5 ms "
             "internal step; waverider examples/make_container.py). Its reference experiment: "
             "<a href=\"fmi-ls-ref.html\">fmi-ls-ref.html</a>.</p>\n</body></html>\n")
    with zipfile.ZipFile(fmu, "a", zipfile.ZIP_DEFLATED) as z:
        assert not [n for n in z.namelist() if n.startswith(("extra/", "documentation/"))], "already has the files"
        z.writestr(f"{LS_REF}/default.ssv", "\n".join(ssv))
        z.writestr(f"{LS_REF}/smoke-test.csv", experiment)
        z.writestr(f"{LS_REF}/smoke-test_ref.csv", reference_run(parameters))
        z.writestr(f"{LS_REF}/fmi-ls-manifest.xml", manifest)
        z.writestr("documentation/fmi-ls-ref.html", html)
        z.writestr("documentation/index.html", index)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "dist")
