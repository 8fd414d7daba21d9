"""The InitialUnknowns' declared `dependencies` against the FMUs (issue 24), FMI 2.0 and 3.0.

build.rs fills them in from each description's own variables and Outputs/Derivatives
(build_deps.rs): a state or calculated parameter depends on the parameters only, an output or a
derivative on the inputs its Outputs/Derivatives entry lists and the parameters. A known declared
absent must not move the unknown: for every input (the only knowns ever left out) a fresh instance
(Co-Simulation and Model Exchange) is initialized with that input changed, and every InitialUnknown that does not list it must read
the same after ExitInitializationMode as without the change (a finite difference: only the plant
provides directional derivatives, and it is also asked for them in Initialization Mode). Without
these declarations OMSimulator reported a 13-signal algebraic loop at initialization
(tests/python/test_omsimulator.py::test_ssps_load_as_shipped). The Outputs' dependencies are
tested the same way in Continuous-Time Mode by test_fmi3.py::test_declared_output_dependencies.
"""
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave

from waverider import fmu as fmu_loop  # noqa: E402

FMUS = ["HypersonicVehicle", "LqrRigid", "LqrFlexible", "LqiScheduled", "Command"]
_UNZIPPED = {}


def path_of(name, standard):
    return str((fmu_loop.DIST / "fmi3" if standard == 3 else fmu_loop.DIST) / f"{name}.fmu")


def unzipped(path):
    if path not in _UNZIPPED:
        _UNZIPPED[path] = extract(path)
    return _UNZIPPED[path]


def initialized(name, standard, interface, changed=None, k=0):
    """An instance of `name` ("cs" or "me") in Initialization Mode with {vr: value} set; returns
    (instance, the getter)."""
    path = path_of(name, standard)
    md = read_model_description(path)
    cls = {("cs", 2): FMU2Slave, ("cs", 3): FMU3Slave, ("me", 2): FMU2Model, ("me", 3): FMU3Model}[interface, standard]
    fmu = cls(guid=md.guid, unzipDirectory=unzipped(path), modelIdentifier=md.modelExchange.modelIdentifier,
              instanceName=f"init{standard}{interface}-{name}-{k}")
    fmu.instantiate()
    if standard == 3:
        fmu.enterInitializationMode(startTime=0.0)
        set_, get = fmu.setFloat64, fmu.getFloat64
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        set_, get = fmu.setReal, fmu.getReal
    for vr, v in (changed or {}).items():
        set_([vr], [v])
    return fmu, get


def plant_trim():
    """The plant's start state (its trim at Ma 8 / 26 km), by name: the controllers' inputs are set
    there (their start values, 0 for the states, saturate LqrRigid's and LqrFlexible's outputs, where
    no input moves them)."""
    plant, get = initialized("HypersonicVehicle", 2, "cs")
    plant.exitInitializationMode()
    md = read_model_description(path_of("HypersonicVehicle", 2))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    x = dict(zip(fmu_loop.STATES, get([vr[n] for n in fmu_loop.STATES])))
    plant.freeInstance()
    return x


@pytest.mark.parametrize("interface", ["cs", "me"])
@pytest.mark.parametrize("standard", [2, 3])
@pytest.mark.parametrize("name", FMUS)
def test_declared_initial_dependencies(name, standard, interface):
    md = read_model_description(path_of(name, standard))
    real = ("Real", "Float64")
    # Scalars (fmpy reads an FMI 3.0 array, K or x_trim, only with its length).
    unknowns = [u for u in md.initialUnknowns if u.variable.type in real and not u.variable.dimensions]
    assert unknowns, name
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type in real]
    parameters = {v.name for v in md.modelVariables if v.causality == "parameter"}
    vrs = [u.variable.valueReference for u in unknowns]
    for u in unknowns:
        if name == "Command" and u.variable.causality == "output":
            # v_ref, h_ref depend on time (FMI 2.0 cannot name it: no list; FMI 3.0: Outputs only).
            assert u.dependencies is None or standard == 3, u.variable.name
            continue
        assert u.dependencies is not None, f"{name}: InitialUnknown {u.variable.name} declares no dependencies"
        deps = {d.name for d in u.dependencies}
        # Every parameter, and nothing that is not a known at initialization.
        assert parameters <= deps, (u.variable.name, parameters - deps)
        assert deps <= parameters | {v.name for v in inputs} | {"time"}, (u.variable.name, deps)

    at = {}
    if name != "HypersonicVehicle":
        trim = plant_trim()
        at = {v.valueReference: trim[v.name] for v in inputs if v.name in trim}
    base, get = initialized(name, standard, interface, at)
    y0 = np.array(get(vrs))
    base.exitInitializationMode()
    y0_after = np.array(get(vrs))
    # The plant's directional derivatives in Initialization Mode: d(state)/d(input) = 0.
    if name == "HypersonicVehicle":
        probe, _ = initialized(name, standard, interface, k=99)
        states = [vrs[i] for i, u in enumerate(unknowns) if u.variable.name in fmu_loop.STATES]
        for inp in inputs:
            dd = np.array(probe.getDirectionalDerivative(states, [inp.valueReference], [1.0]))
            assert np.all(dd == 0.0), (inp.name, dd)
        probe.freeInstance()
    base.freeInstance()
    scale = np.maximum(np.abs(y0_after), 1.0)
    moved_any = False
    for k, inp in enumerate(inputs):
        u0 = float(at.get(inp.valueReference, inp.start if inp.start is not None else 0.0))
        d = 1e-6 * max(abs(u0), 1.0)
        fmu, get_k = initialized(name, standard, interface, {**at, inp.valueReference: u0 + d}, k + 1)
        fmu.exitInitializationMode()
        sens = np.abs(np.array(get_k(vrs)) - y0_after) / d
        fmu.freeInstance()
        for i, u in enumerate(unknowns):
            declared = u.dependencies is None or any(dep.name == inp.name for dep in u.dependencies)
            if declared:
                moved_any |= bool(sens[i] > 1e-6 * scale[i])
            else:
                assert sens[i] <= 1e-9 * scale[i], (
                    f"{name} FMI {standard}.0: InitialUnknown {u.variable.name} moves with input {inp.name} "
                    f"(|d/d{inp.name}| = {sens[i]:.3e}) but its dependencies do not list it")
    # The test can fail: some declared input dependency is real (the plant's thrust on phi; in Model
    # Exchange the controllers' outputs on their state inputs, while in Co-Simulation their output
    # before the first step is u*, whatever the inputs: the declaration serves both interfaces).
    assert moved_any or not inputs or (interface == "cs" and name != "HypersonicVehicle"), name
    assert np.all(np.isfinite(y0))
