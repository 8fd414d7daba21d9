"""The declared `dependencies` against the finite-difference sparsity of the FMUs (issue 24).

The declarations (ModelStructure) say which knowns each unknown depends on; without them
OMSimulator reported a 13-signal algebraic loop at initialization
(tests/python/test_omsimulator.py::test_ssps_load_as_shipped). Here they are compared with what
the FMUs do, measured independently of them:

* InitialUnknowns: every known (each parameter and each Real input) is changed in its own fresh
  instance before ExitInitializationMode (a Real by 1e-6 of its size, an Integer or Boolean to
  another allowed value) and every scalar Real InitialUnknown is read after it;
* Outputs and Derivatives (the plant, Model Exchange, Continuous-Time Mode): every state and input
  changed by central differences, at two points.

A known that moves an unknown by more than 1e-12 of the unknown's size (max(|y|, 1)) and is not
declared fails: round-off stays below 1e-15. For the plant, whose declarations are exact
(build_deps.rs: its states' lists are written from the start equations and its outputs' derived
through them), a declared known that moves nothing at all, at the default start nor at a
perturbed one, fails too, except `gamma` and `der(h)` on the trim's parameters: they read alpha
and theta, whose difference at every start is dtheta0 - dalpha0 (the trim is level), so the
trim's parameters reach them at round-off only. The other FMUs declare every parameter for their
InitialUnknowns (a superset, build_deps.rs): for them only the missing direction is asserted.
test_declared_dependencies_can_fail shows both directions catch a wrong declaration.
test_fmi3.py::test_declared_output_dependencies checks every FMU's Outputs in Model Exchange.
"""
import ctypes
import functools
import re

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave

from waverider import fmu as fmu_loop  # noqa: E402

PLANT = "HypersonicVehicle"
FMUS = [PLANT, "LqrRigid", "LqrFlexible", "LqiScheduled", "Command", "Actuators"]
REAL = ("Real", "Float64")
CLEAR = 1e-12  # a change above this, relative to max(|y|, 1), is a dependency
# The plant's perturbed start (the second point): every state off its trim.
PERTURBED = {"dv0": 5.0, "dalpha0": 0.005, "dq0": 0.01, "dh0": 10.0, "dtheta0": 0.01}


def path_of(name, standard):
    return str((fmu_loop.DIST / "fmi3" if standard == 3 else fmu_loop.DIST) / f"{name}.fmu")


@functools.cache
def description(name, standard):
    path = path_of(name, standard)
    return read_model_description(path), extract(path)


def instance(name, standard, interface, k):
    md, unzipped = description(name, standard)
    cls = {("cs", 2): FMU2Slave, ("cs", 3): FMU3Slave, ("me", 2): FMU2Model, ("me", 3): FMU3Model}[interface, standard]
    fmu = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier,
              instanceName=f"deps{standard}{interface}-{name}-{k}")
    fmu.instantiate()
    return fmu


def set_value(fmu, standard, var, value):
    if standard == 2:
        f = {"Real": fmu.setReal, "Integer": fmu.setInteger, "Enumeration": fmu.setInteger, "Boolean": fmu.setBoolean}
    else:
        f = {"Float64": fmu.setFloat64, "Int32": fmu.setInt32, "Enumeration": fmu.setInt64, "Boolean": fmu.setBoolean}
    f[var.type]([var.valueReference], [value])


def start_of(var):
    if var.type in REAL:
        return float(var.start) if var.start is not None else 0.0
    if var.type == "Boolean":
        return str(var.start).lower() in ("true", "1")
    return int(var.start)


def changed(var, md):
    """Another value of `var`: a Real moved by 1e-6 of its size (m_modal, 0 = "equal to m", to 1.01 m),
    an Integer to its neighbour inside [min, max], a Boolean flipped."""
    s = start_of(var)
    if var.type in REAL:
        if var.name == "m_modal" and s == 0.0:
            return 1.01 * start_of(next(v for v in md.modelVariables if v.name == "m"))
        return s + 1e-6 * max(abs(s), 1.0)
    if var.type == "Boolean":
        return not s
    if var.type == "Enumeration":
        values = sorted(int(i.value) for i in var.declaredType.items)
        return next(v for v in values if v != s)
    hi = int(var.max) if var.max is not None else s + 1
    return s + 1 if s + 1 <= hi else s - 1


def knowns_of(md):
    """The knowns at initialization: the scalar parameters and Real inputs (not Strings)."""
    return [v for v in md.modelVariables if not v.dimensions and (
        (v.causality == "parameter" and v.type != "String") or (v.causality == "input" and v.type in REAL))]


def initial_unknowns(md):
    """The scalar Real InitialUnknowns (fmpy reads an FMI 3.0 array, K or x_trim, only with its length)."""
    return [u for u in md.initialUnknowns if u.variable.type in REAL and not u.variable.dimensions]


@functools.cache
def plant_trim():
    """The plant's start state (its trim at Ma 8 / 26 km) by name: the controllers' state inputs
    are set there (their start values, 0 for the states, saturate the regulators' outputs)."""
    md, _ = description(PLANT, 2)
    fmu = instance(PLANT, 2, "cs", 0)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    x = dict(zip(fmu_loop.STATES, fmu.getReal([vr[n] for n in fmu_loop.STATES])))
    fmu.freeInstance()
    return x


def base_point(name, standard, perturbed):
    """{variable: value} set in Initialization Mode: the plant's (perturbed) start; the others'
    state inputs at the plant's trim (perturbed: 1 % and 1e-3 off it)."""
    md, _ = description(name, standard)
    if name == PLANT:
        return {v.name: PERTURBED[v.name] for v in md.modelVariables if perturbed and v.name in PERTURBED}
    trim = plant_trim()
    return {v.name: trim[v.name] * (1.01 if perturbed else 1.0) + (1e-3 if perturbed else 0.0)
            for v in md.modelVariables if v.causality == "input" and v.name in trim}


@functools.cache
def initial_sparsity(name, standard, interface, perturbed, only_inputs=False):
    """{unknown: {known: |change| / max(|y|, 1)}} after ExitInitializationMode, each known (or
    each input) changed alone in a fresh instance."""
    md, _ = description(name, standard)
    by_name = {v.name: v for v in md.modelVariables}
    unknowns = initial_unknowns(md)
    base = base_point(name, standard, perturbed)

    def initialized(values, k):
        fmu = instance(name, standard, interface, k)
        if standard == 2:
            fmu.setupExperiment(startTime=0.0)
            for n, v in values.items():
                set_value(fmu, 2, by_name[n], v)
            fmu.enterInitializationMode()
        else:
            for n, v in values.items():
                set_value(fmu, 3, by_name[n], v)
            fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        vrs = [u.variable.valueReference for u in unknowns]
        y = np.array(fmu.getReal(vrs) if standard == 2 else fmu.getFloat64(vrs))
        fmu.freeInstance()
        return y

    y0 = initialized(base, 0)
    assert np.all(np.isfinite(y0)), name
    scale = np.maximum(np.abs(y0), 1.0)
    out = {u.variable.name: {} for u in unknowns}
    for k, var in enumerate(v for v in knowns_of(md) if v.causality == "input" or not only_inputs):
        try:
            rel = np.abs(initialized({**base, var.name: changed(var, md)}, k + 1) - y0) / scale
        except FMICallException as e:
            # A value that no longer exists (LqrFlexible's K[1,10] with modes = 2: a clear error,
            # never a fatal one) moved with the known.
            assert e.status == 3, (name, var.name, e)
            rel = np.full(len(unknowns), np.inf)
        for u, r in zip(unknowns, rel):
            out[u.variable.name][var.name] = float(r)
    return out


def declared(entries):
    """{unknown: the known names its `dependencies` list, or None (all knowns)}."""
    return {u.variable.name: None if u.dependencies is None else {d.name for d in u.dependencies} for u in entries}


def problems(decl, measured, exact, allowed=None):
    """What the declarations get wrong against the measured sparsities (one dict per point): a
    known that clearly moves an unknown and is not declared ("missing"), and where `exact`, a
    declared known that moves it at no point, outside `allowed` ({unknown: knowns}) ("extra")."""
    out = []
    for unknown, deps in decl.items():
        if unknown not in measured[0]:
            continue
        knowns = measured[0][unknown]
        for known in knowns:
            if known == unknown:
                continue  # an output that is itself a state is its own known, not a dependency
            moves = [m[unknown][known] for m in measured]
            listed = deps is None or known in deps
            if not listed and max(moves) > CLEAR:
                out.append(f"missing: {unknown} moves with {known} (by {max(moves):.1e} of its size) but does not list it")
            if exact and deps is not None and known in deps and max(moves) == 0.0 and \
                    known not in (allowed or {}).get(unknown, set()):
                out.append(f"extra: {unknown} lists {known}, which moves it at no point")
    return out


def plant_round_off(decl):
    """`gamma` and `der(h)` may list the trim's parameters without moving: those alpha and theta share."""
    common = decl["alpha"] & decl["theta"]
    return {"gamma": common, "der(h)": common}


def test_plant_declares_the_dependencies_of_its_start_equations():
    """The hand-written lists (modelDescription/HypersonicVehicle.xml) say what the start equations
    read, in names, and build_deps.rs composes the outputs' from them (independent facts here)."""
    md, _ = description(PLANT, 2)
    decl = declared(md.initialUnknowns)
    vehicle = {v.name for v in md.modelVariables if v.causality == "parameter"} - {
        "zeta", "mach0", "h0", "trim_start", "dv0", "dalpha0", "dq0", "dh0", "dtheta0", "tolerance", "max_steps"}
    trim = vehicle | {"mach0", "h0"}
    assert decl["v"] == {"mach0", "h0", "dv0"} and decl["h"] == {"h0", "dh0"} and decl["q"] == {"dq0"}
    assert decl["eta1_dot"] == decl["eta2_dot"] == decl["eta3_dot"] == set()
    assert decl["alpha"] == trim | {"trim_start", "dalpha0"} and decl["theta"] == trim | {"trim_start", "dtheta0"}
    assert decl["eta1"] == trim | {"trim_start"} and decl["v_trim"] == {"mach0", "h0"} and decl["alpha_trim"] == trim
    assert decl["mach"] == {"mach0", "h0", "dv0", "dh0"} and decl["der(theta)"] == {"dq0"} and decl["der(eta1)"] == set()
    assert decl["thrust"] == trim | {"trim_start", "dv0", "dalpha0", "dh0", "phi"}
    assert decl["lift"] == decl["thrust"] | {"delta_e"}
    # No parameter is declared for what it cannot change at initialization.
    assert not [u for u, d in decl.items() if d is None or d & {"tolerance", "max_steps", "zeta"}]


@pytest.mark.parametrize("standard", [2, 3])
@pytest.mark.parametrize("name", FMUS)
def test_declared_initial_dependencies(name, standard):
    """The InitialUnknowns against their finite-difference sparsity (Co-Simulation; for the
    controllers Model Exchange, where their outputs see their inputs). The plant at its default and
    its perturbed start, exactly; the others at their inputs at the plant's trim, no dependency
    missing. Each FMU's parameters in FMI 2.0, its inputs in both (the FMI 3.0 description is
    rendered from the FMI 2.0 one, and test_fmi3_dependencies_are_the_fmi2_ones checks that its
    lists are the FMI 2.0 ones by name, so the FMI 2.0 measurement covers them)."""
    md, _ = description(name, standard)
    decl = declared(initial_unknowns(md))
    # The controllers in Model Exchange, where their outputs see their inputs; the Actuators in
    # Co-Simulation, the only interface with an input_delay.
    interface = "me" if name.startswith(("Lqr", "Lqi")) else "cs"
    points = [False, True] if name == PLANT else [False]
    measured = [initial_sparsity(name, standard, interface, p, standard == 3 and name != PLANT) for p in points]
    exact = name == PLANT
    found = problems(decl, measured, exact, plant_round_off(decl) if exact else None)
    assert not found, f"{name} FMI {standard}.0:\n" + "\n".join(found)
    # Not trivially empty: some declared known moves some unknown clearly (the FMI 3.0 Command has
    # no input, its only knowns there).
    assert (standard == 3 and name == "Command") or any(r > CLEAR for point in measured for m in point.values() for r in m.values()), name


def listed(md, section):
    """{variable: the names its `dependencies` list} of one ModelStructure section, an FMI 2.0 array
    element under its array's name (K[1,2] as K, as FMI 3.0 declares it) with the union of its
    elements' lists; no list is written out as what FMI 2.0.5 §2.2.8 says it means, every known:
    the inputs and states (Outputs, Derivatives), also the parameters (InitialUnknowns)."""
    def base(name):
        return re.sub(r"\[[0-9,]*\]$", "", name)

    states = {base(d.variable.derivative.name) for d in md.derivatives}
    knowns = {base(v.name) for v in md.modelVariables if v.causality == "input"} | states
    if section == "initialUnknowns":
        knowns |= {base(v.name) for v in md.modelVariables if v.causality == "parameter"}
    out = {}
    for u in getattr(md, section):
        deps = knowns if u.dependencies is None else {base(d.name) for d in u.dependencies}
        out.setdefault(base(u.variable.name), set()).update(deps)
    return out


@pytest.mark.parametrize("name", FMUS)
def test_fmi3_dependencies_are_the_fmi2_ones(name):
    """The FMI 3.0 description's Outputs, ContinuousStateDerivatives and InitialUnknowns list, by
    name, what the FMI 2.0 one lists (build_fmi3.rs renders the one from the other), so the FMI 2.0
    measurements of this file cover the FMI 3.0 FMUs' parameters. The one difference is the
    Command's outputs, which list time in FMI 3.0 (FMI 2.0 cannot name it: test_fmi3.py)."""
    md2, md3 = description(name, 2)[0], description(name, 3)[0]
    for section in ["outputs", "derivatives", "initialUnknowns"]:
        fmi2, fmi3 = listed(md2, section), listed(md3, section)
        if name == "Command" and section == "outputs":
            fmi2 = {k: d | {"time"} for k, d in fmi2.items()}
        assert fmi3 == fmi2, (name, section, {k: (fmi2.get(k), fmi3.get(k)) for k in fmi2.keys() | fmi3.keys()
                                              if fmi2.get(k) != fmi3.get(k)})
    # Not vacuous: the FMI 3.0 lists are specific (not every known), as measured in FMI 2.0 above.
    if name == PLANT:
        fmi3 = listed(md3, "initialUnknowns")
        assert fmi3["v"] == {"mach0", "h0", "dv0"} and "delta_e" in fmi3["lift"] - fmi3["thrust"]
        assert listed(md3, "outputs")["thrust"] == {"v", "alpha", "h", "eta1", "eta2", "eta3", "phi"}


@functools.cache
def plant_output_sparsity(standard, point):
    """{output or derivative: {state or input: |central difference| / max(|y|, 1)}}, the plant in
    Continuous-Time Mode at its trim (point 0) or 1e-3..1 % off it with other inputs (point 1)."""
    md, _ = description(PLANT, standard)
    fmu = instance(PLANT, standard, "me", 100 + point)
    if standard == 2:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    get = fmu.getReal if standard == 2 else fmu.getFloat64
    set_ = fmu.setReal if standard == 2 else fmu.setFloat64
    states = [d.variable.derivative for d in md.derivatives]
    inputs = [v for v in md.modelVariables if v.causality == "input"]
    unknowns = [u.variable for u in md.outputs if u.variable.type in REAL] + [d.variable for d in md.derivatives]
    x0 = np.array(get([s.valueReference for s in states]))
    u0 = np.array(get([v.valueReference for v in inputs]))
    if point:
        x0 = x0 + np.array([5, 0.005, 0.01, 3, 0.004, 0.01, 0.02, 0.005, 0.01, 0.002, 0.005])
        u0 = u0 * 1.05

    def y(x, u):
        fmu.setContinuousStates((ctypes.c_double * len(x))(*x), len(x))
        set_([v.valueReference for v in inputs], list(u))
        return np.array(get([v.valueReference for v in unknowns]))

    scale = np.maximum(np.abs(y(x0, u0)), 1.0)
    out = {v.name: {} for v in unknowns}
    for j, var in enumerate(states + inputs):
        x, u = x0.copy(), u0.copy()
        vec, k = (x, j) if j < len(states) else (u, j - len(states))
        h = 1e-6 * max(abs(vec[k]), 1e-2)
        vec[k] += h
        yp = y(x, u)
        vec[k] -= 2 * h
        ym = y(x, u)
        for v, r in zip(unknowns, np.abs(yp - ym) / scale):
            out[v.name][var.name] = float(r)
    fmu.freeInstance()
    return out


@pytest.mark.parametrize("standard", [2, 3])
def test_plant_outputs_and_derivatives_are_their_sparsity(standard):
    """Each Output's and Derivative's declared states and inputs are exactly those that move it
    (Model Exchange, two points): the forces read v, alpha, h and the eta (not q, theta or the
    eta_dot), thrust phi but not delta_e; der(h) = v sin(theta - alpha); der(theta) = q."""
    md, _ = description(PLANT, standard)
    decl = declared([u for u in md.outputs if u.variable.type in REAL] + list(md.derivatives))
    measured = [plant_output_sparsity(standard, p) for p in (0, 1)]
    found = problems(decl, measured, exact=True)
    assert not found, f"FMI {standard}.0:\n" + "\n".join(found)
    assert decl["thrust"] == {"v", "alpha", "h", "eta1", "eta2", "eta3", "phi"}
    assert decl["der(h)"] == {"v", "alpha", "theta"} and decl["der(theta)"] == {"q"}


def test_declared_dependencies_can_fail():
    """Negative controls: the plant's parsed declarations made wrong in each direction are caught,
    by the comparison the tests above use on the same measurements."""
    md, _ = description(PLANT, 2)
    decl = declared(initial_unknowns(md))
    measured = [initial_sparsity(PLANT, 2, "cs", p) for p in (False, True)]
    allowed = plant_round_off(decl)
    assert problems(decl, measured, True, allowed) == []
    wrong = {**decl, "thrust": decl["thrust"] - {"phi"}}
    assert problems(wrong, measured, True, allowed) == [
        "missing: thrust moves with phi (by %.1e of its size) but does not list it" % max(m["thrust"]["phi"] for m in measured)]
    wrong = {**decl, "v": decl["v"] | {"zeta"}}
    assert problems(wrong, measured, True, allowed) == ["extra: v lists zeta, which moves it at no point"]
    # The earlier rule (every parameter for every InitialUnknown) is refused as over-declared.
    every = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert any(p.startswith("extra: v lists") for p in problems({**decl, "v": every}, measured, True, allowed))
    # Outputs: lift said to depend on q, der(alpha) said not to.
    outputs = declared([u for u in md.outputs if u.variable.type in REAL] + list(md.derivatives))
    me = [plant_output_sparsity(2, p) for p in (0, 1)]
    assert problems({**outputs, "lift": outputs["lift"] | {"q"}}, me, True) == ["extra: lift lists q, which moves it at no point"]
    assert [p.split(" (")[0] for p in problems({**outputs, "der(alpha)": outputs["der(alpha)"] - {"q"}}, me, True)] == [
        "missing: der(alpha) moves with q"]
