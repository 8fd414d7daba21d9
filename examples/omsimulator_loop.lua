-- The regulator loop of MODEL.md §13 built from the FMUs with OMSimulator's Lua API (issue 24):
-- HypersonicVehicle (flexible, Ma 8 / 26 km, dv0 = +10 m/s, dalpha0 = +0.01 rad) <-> a controller,
-- Co-Simulation, 5 ms, 30 s; the plant's states to the result file.
--
--   OMSimulator examples/omsimulator_loop.lua        (from the repository root, after `make fmus`)
--
-- writes omsimulator_loop.csv. OMSimulator's master is Jacobi, and the controller's initialization
-- output (its trim u*) reaches the plant before the first step: the loop equals
-- `waverider simulate --controller flexible --ordering jacobi --first-input trim`
-- (tests/python/test_omsimulator.py). With LqrRigid the plant cannot complete the step from
-- t = 0.320 s (its elevator shock detaches): OMSimulator logs the plant's Discard and stops there.

local controller = "LqrFlexible" -- the one line to change: "LqrRigid" or "LqrFlexible"

local dist = os.getenv("WAVERIDER_DIST") or "dist"
local states = {"v", "alpha", "q", "h", "theta", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"}
local inputs = {"phi", "delta_e"}

oms_setCommandLineOption("--suppressPath=true")
oms_newModel("loop")
oms_addSystem("loop.root", oms_system_wc)          -- weakly coupled: Co-Simulation FMUs
oms_addSubModel("loop.root.plant", dist .. "/HypersonicVehicle.fmu")
oms_addSubModel("loop.root.controller", dist .. "/" .. controller .. ".fmu")
for _, x in ipairs(states) do
  oms_addConnection("loop.root.plant." .. x, "loop.root.controller." .. x)
end
for _, u in ipairs(inputs) do
  oms_addConnection("loop.root.controller." .. u, "loop.root.plant." .. u)
end

oms_setFixedStepSize("loop.root", 0.005)
oms_setStartTime("loop", 0.0)
oms_setStopTime("loop", 30.0)
oms_setResultFile("loop", "omsimulator_loop.csv")
oms_removeSignalsFromResults("loop", ".*")         -- the result file: the plant's states only
for _, x in ipairs(states) do
  oms_addSignalsToResults("loop", "loop\\.root\\.plant\\." .. x)
end

oms_instantiate("loop")
-- Parameters (the FMUs' defaults for the rest: mach0 = 8, h0 = 26000 m, the flexible plant).
oms_setReal("loop.root.plant.dv0", 10.0)
oms_setReal("loop.root.plant.dalpha0", 0.01)
oms_initialize("loop")
oms_simulate("loop")
oms_terminate("loop")
oms_delete("loop")
