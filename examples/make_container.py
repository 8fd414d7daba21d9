"""Builds dist/ClosedLoopLqrFlexible.fmu: a container FMU (fmpy.container_fmu) of
HypersonicVehicle + LqrFlexible in closed loop, exposing the plant's 11 states and the control.

Internal step 5 ms (fixedInternalStepSize, required by fmpy's container runtime). The flight
condition and perturbation are container parameters mapped to the plant (defaults Ma 8, 26 km,
dv0 = +10 m/s, dalpha0 = +0.01 rad) and to the controller's design point (mach0, h0).
fmpy 0.3.32 writes FMI 2 connection types as "Real", which its own runtime rejects: the
connectors are passed as Float64 copies (FMI.md).

The container carries its own FMI-LS-REF files (add_ls_ref; docs/fmi-ls-ref.md): fmu-build writes
them (fmu-build/src/container.rs, the writer of every FMU's) into dist/ls-ref/ClosedLoopLqrFlexible/
and they are copied in: its default parameters, a 1 s smoke test of the closed loop and its
reference, made by the library (as `waverider simulate --plant flexible --controller flexible
--ordering jacobi --first-input trim` runs it, the convention of fmpy's container runtime), and
documentation/fmi-ls-ref.html.

usage: python examples/make_container.py [dist]
"""
import sys
import tempfile
import zipfile
from xml.etree import ElementTree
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


def add_ls_ref(fmu: Path, parameters: dict[str, float]) -> None:
    """The container's FMI-LS-REF files: the tree fmu-build wrote into dist/ls-ref/<model>/ (the
    writer of every FMU's files, fmu-build/src/container.rs), copied in as it is, and
    documentation/index.html. Refuses to build a container whose parameters are not the ones of
    default.ssv."""
    tree = fmu.parent / "ls-ref" / fmu.stem
    ssv = tree / "extra" / "org.fmi-standard.fmi-ls-ref" / "default.ssv"
    if not ssv.is_file():
        raise SystemExit(f"make_container: {ssv} is missing; run fmu-build first (make fmus)")
    ns = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    written: dict[str, float] = {}
    for p in ElementTree.parse(ssv).getroot().iterfind("ssv:Parameters/ssv:Parameter", ns):
        real = p.find("ssv:Real", ns)
        if real is None:
            raise SystemExit(f"make_container: {ssv}: parameter {p.get('name')} is not a Real")
        written[p.get("name", "")] = float(real.get("value", "nan"))
    if written != parameters:
        raise SystemExit(f"make_container: the container's parameters {parameters} are not those of {ssv}: {written}")
    index = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ClosedLoopLqrFlexible</title></head><body>\n"
             "<h1>ClosedLoopLqrFlexible</h1>\n<p>HypersonicVehicle + LqrFlexible in closed loop (fmpy container FMU, 5 ms "
             "internal step; waverider examples/make_container.py). Its reference experiment: "
             "<a href=\"fmi-ls-ref.html\">fmi-ls-ref.html</a>.</p>\n</body></html>\n")
    with zipfile.ZipFile(fmu, "a", zipfile.ZIP_DEFLATED) as z:
        assert not [n for n in z.namelist() if n.startswith(("extra/", "documentation/"))], "already has the files"
        for f in sorted(p for p in tree.rglob("*") if p.is_file()):
            z.write(f, f.relative_to(tree).as_posix())
        z.writestr("documentation/index.html", index)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "dist")
