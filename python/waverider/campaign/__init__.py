"""Monte Carlo campaign of waverider closed loops on Dask, with results that survive faults.

**What is flown.** A campaign specification (``--spec FILE.toml``; default
``examples/campaigns/default.toml``, today's campaign) gives the distributions of the uncertain
plant parameters, the scenario, the controllers, the horizon, the step and the seed::

    seed = 1
    scenario = "regulate"                  # or "track"
    engine = "native"                      # or "fmu" (the same rows)
    controllers = ["LqrRigid", "LqrFlexible"]
    duration = 30.0                        # s; default: the scenario's (library)
    step = 0.005                           # s; default: the library's
    [parameters]
    m     = { dist = "normal", mean = 2000.0, sd = 60.0 }
    x_cg  = { dist = "uniform", low = -17.3, high = -16.3 }
    I_yy  = { dist = "truncated_normal", mean = 5e5, sd = 2.5e4, low = 4e5, high = 6e5 }
    dv0   = { dist = "fixed", value = 10.0 }   # or simply: dv0 = 10.0

Any plant parameter of MODEL.md §11 (its names: ``waverider.Vehicle().params``) and the plant
FMU's start values ``mach0``, ``h0`` and ``dv0`` .. ``dtheta0`` can be given; the others keep the
library's nominal values (for ``regulate`` the nominal scenario of ``waverider scenario --json``,
for ``track`` its scenario (a)). ``--seed``, ``--controllers``, ``--scenario``, ``--engine`` and
``--duration`` override the spec. A bad spec (an unknown key or parameter, an impossible
distribution, a value outside the parameter's range, which is the library's: the plant FMU's
fmi2SetReal check and, per sample, ``waverider.Vehicle``) is refused before any run with one
message naming the key.

**Sampling.** ``numpy.random.default_rng(seed)`` draws, for each parameter in the order of the
spec, one vector of ``--runs`` values (a fixed value draws nothing; a truncated normal is the
inverse CDF of one uniform draw). Sample id i is element i of every vector: the samples are a
function of (spec, seed, runs) alone, so a resumed campaign, which must have the same three (the
results directory records them), flies exactly the samples of an uninterrupted one.

**Engines.** ``--engine native`` (spec key ``engine``; the default) flies each run with the
library's loop (``waverider._native._NativeCampaign``: the FMUs' set-up and Gauss-Seidel loop
restated on the library's types, the GIL released, the controllers designed once per run
process); ``--engine fmu`` flies the FMUs in fmpy (``waverider.fmu.run``). Both give the same
rows bit for bit (test_campaign_engines.py), plus the column ``engine``; the native engine needs no
FMU but the plant's (the spec's range checks). The engine is not part of the campaign's record:
``--resume`` may continue a campaign with the other engine.

**Scenarios.** ``regulate``: each controller (designed at the nominal Ma 8 / 26 km model; it does
not know the sample) flies the sampled plant from its own trim plus dv0 / dalpha0 (default +10 m/s,
+0.01 rad), Gauss-Seidel (``waverider.fmu.run``). ``track``: issue 11's scenario (a) from
``waverider scenario --json`` (``track.a``): the plant starts at its trim, the ``Command`` FMU
steps the targets to +30 m/s and +600 m at t = 1 s (absolute targets, shaped by the library's
rate limits), and a tracking controller (``LqiScheduled``) follows ``v_ref``, ``h_ref``; a
regulator ignores them and keeps its design trim. Track runs also record ``v_error`` and
``h_error`` (final |v - v_ref|, |h - h_ref|); the summary gives the fraction within the
steady-state thresholds of (a) (``track.steady_v``, ``steady_h``). Their ``verdict`` is that of
``waverider simulate --command``: the rule with the ``trim`` reference applied to x(t) - x_r(t),
x_r(t) the library's reference path (the plant's trim at v_ref, h_ref of each row,
``Vehicle._reference_path``), so ``converged`` means at the commanded condition at the horizon
and ``e_final`` is the distance from the trim at the final command (a regulator that ignores the
command is therefore not ``converged``); if the sampled plant has no trim along the reference the
run keeps the settle verdict below, with the reason.

**Verdicts.** The library's rule with the ``settle`` reference (one definition in
src/sim/scenario.rs, reached natively through ``waverider.fmu.judge``): ``diverged`` at |alpha - alpha*| > 0.2 rad or |q| > 2 rad/s (alpha* the
plant's initial trim) or at the plant's fmi2Discard; ``converged`` when the loop has settled
(the motion within the last 5 s window is smaller than within the 5 s before, and the motion
still to come, extrapolated geometrically, is at most 0.1 of the per-state scale); otherwise
``bounded``. e_final is the distance of the end state from the plant's trim. A sample whose plant
has no trim is ``no trim``; a run that fails inside the FMU is ``error`` and one that gives no
result within ``--run-timeout`` seconds is ``timeout``, each with its message in ``reason``.

**Results.** ``DIR/results.parquet`` is a Parquet dataset directory (``pandas.read_parquet``
reads it): one file per batch of completed runs, each written to a hidden temporary name,
fsync'ed, renamed into place and the directory fsync'ed; a run counts as done (progress bar,
``--resume``) only once its batch is on disk, so a crash loses at most the runs not yet written
and never leaves a partial row. Columns: ``sample``, ``controller``, the spec's parameters,
``verdict``, ``diverged_at``, ``reason``, ``peak_alpha_error``, ``e_final`` (+ ``v_error``,
``h_error`` for ``track``), ``engine``; the key is (sample, controller). ``DIR/campaign.json`` records the
campaign (spec, seed, runs), ``DIR/monte_carlo.csv`` is the sorted export (campaigns of at most
10 000 runs) and ``DIR/monte_carlo.png`` the plot. ``--resume`` reads what is there and runs
only the missing (sample, controller) pairs; without it an existing campaign is refused.

**Faults.** Each Dask worker runs the flights in one child process of its own (started on the
first run, FMUs loaded once there, fmi2Reset between runs), so a run that crashes the process or
hangs in native code costs only that run: the worker kills and replaces the child and records
``error`` / ``timeout`` (the ``--run-timeout`` clock starts once the child has started and loaded
its FMUs). A lost worker costs its running task, which Dask reschedules. A task that fails as a
whole (Dask's KilledWorker, a lost connection, a child that cannot start) is never saved as a
result: the client submits it again up to twice, then leaves its runs missing and exits with
status 3, so that ``--resume`` flies them. A lost client costs the runs not yet written
(``--resume``). A child process never outlives its worker: it asks Linux for SIGKILL when the
worker's thread that started it ends (``PR_SET_PDEATHSIG``, also when the worker is killed in
the middle of a run), so a killed cluster leaves no flight running. Every run, of both
engines and both scenarios, goes to the library's reducer row by row
(``waverider._native._RunReducer``; ``sim::campaign``), which keeps only the rows the verdicts
read (the rule's two windows at the horizon, the last row before them and the one of the
largest |alpha - alpha*|) and, for ``track``, evaluates the reference path x_r(t) as the rows
come (a row waits at most the 1 s to the path's next trim): a run's memory does not grow with
the horizon, nor a worker's with the number of runs (no trajectory is returned to Python).

**Tasks.** A Dask task flies a block of samples (each with every controller), one run per
request to the worker's child process: one sample per task at first, then as many as fly in
about ``TASK_SECONDS`` (2 s) by the seconds per sample measured so far (at most ``MAX_BLOCK``,
and at least 4 tasks per worker left to share out). A lost worker costs its running block;
a failed block's samples are submitted again one by one.

Test-only hooks (environment of the client; forwarded to the workers with the tasks):
``WAVERIDER_CAMPAIGN_FAULT="KIND:SAMPLE:CONTROLLER[,...]"`` with KIND ``hang`` (the run
sleeps in the child process, as a hung native call would), ``crash`` (a segmentation fault in the
child process), ``error`` (the plant FMU is given an input it rejects, a real fmi2Error; natively a
plant the library refuses, m = -1, a real ValueError),
``delay`` (0.5 s of sleep before the run, which then flies as usual) or ``task`` (the Dask task of
that sample raises in the worker, a failure of the cluster, not of a run); and
``WAVERIDER_CAMPAIGN_TRACE=FILE``: every run started is appended to FILE as one line
``session sample controller``. ``WAVERIDER_CAMPAIGN_BATCH_SECONDS`` (default 2) is the longest a
completed run waits in the client before its batch is written; ``WAVERIDER_CAMPAIGN_BLOCK=N``
fixes the samples per task (instead of sizing the blocks from the measured run time).

Dask: a LocalCluster with one single-threaded worker per core by default (--workers N), or an
existing cluster with --scheduler ADDRESS. A progress bar on stderr (tqdm: runs done of total,
runs/s, ETA; --quiet turns it off); at the end a table of the verdict fractions per controller
with 95 % Wilson intervals, and the throughput. examples/monte_carlo.py is a thin wrapper.

Usage (a code block in the rendered reference)::

    python -m waverider.campaign [--spec FILE] [--runs N] [--workers K | --scheduler ADDR] [--seed S]
        [--controllers A,B] [--scenario regulate|track] [--engine native|fmu]
        [--duration S] [--out DIR] [--resume]
        [--run-timeout S] [--quiet]
"""
# The package's modules, bottom up; none of them imports this file, which only re-exports their
# names (the public ones in __all__; the private ones the tests and examples/bench_campaign.py
# reach as `campaign._name`). _types: the shared types; spec: the specification and resolve();
# sampling: the draws; worker: one flight, the child process and the Dask task; store: the results
# directory; report: the summary table and plot; cli: main (__main__.py runs it).
from ._types import Arrays, Campaign, CampaignKey, Distribution, Engine, Row, RunConfig, Sample
from .spec import (CONTROLLERS, DEFAULT_SPEC, DISTRIBUTIONS, ENGINES, KNOWN_CONTROLLERS, SCENARIOS, SPEC_KEYS, START_PARAMS,
                   SpecError, check_ranges, load_spec, model_parameter_names, parse_controllers, parse_distribution, parse_engine,
                   parse_spec, resolve, scenario_defaults)
from .sampling import draw, draw_arrays, sample
from .worker import (PARENT_ENV, ChildStartError, Reply, failed_row, fly, run_block, run_sample, serve, _Child as _Child,
                     _fmu as _fmu, _no_trim as _no_trim, _watch_parent as _watch_parent)
from .store import (CSV_LIMIT, MANIFEST, RESULTS, ResultStore, ResultsError, columns, export_csv, lock_campaign,
                    write_atomic)
from .report import VERDICTS, Z95, plots, summary, wilson
from .cli import MAX_BLOCK, RESUBMITS, TASK_SECONDS, main, _compare as _compare

__all__ = ["CONTROLLERS", "KNOWN_CONTROLLERS", "ENGINES", "Engine", "parse_engine", "run_block", "TASK_SECONDS",
           "MAX_BLOCK", "SCENARIOS", "START_PARAMS", "DISTRIBUTIONS", "VERDICTS", "SPEC_KEYS",
           "DEFAULT_SPEC", "RESULTS", "MANIFEST", "CSV_LIMIT", "RESUBMITS", "Z95", "Distribution", "Sample", "Row",
           "Arrays", "CampaignKey", "Campaign", "RunConfig", "Reply", "SpecError", "model_parameter_names",
           "parse_distribution", "parse_spec", "parse_controllers", "load_spec", "scenario_defaults", "resolve",
           "check_ranges", "draw_arrays", "sample", "draw", "fly", "PARENT_ENV", "serve", "ChildStartError",
           "run_sample", "failed_row", "columns", "ResultsError", "lock_campaign", "ResultStore", "write_atomic",
           "export_csv", "wilson", "summary", "plots", "main"]
