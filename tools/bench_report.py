"""The performance chapter's figures (issue 25), generated, never typed.

    python tools/bench_report.py collect [--criterion DIR ...] [--since UTC] [--out FILE]
    python tools/bench_report.py tables [--results FILE] [--page docs/performance.md]
    python tools/bench_report.py check  [--results FILE] [--page docs/performance.md]

`collect` (the last step of `make bench`) writes one results file, benches/results/bench.json:
the command, the machine (CPU model, cores, OS), the date (UTC), the commit (and whether the work
tree was clean), criterion's estimates of every benchmark under each --criterion directory
(default target/criterion: the median and its 95 % interval, in ns, and the benchmark's own
timestamp), and the newest file of each Python benchmark in benches/results/
(`<name>-<UTC timestamp>.json`, as bench_python.py, bench_lpv.py and the campaign benchmark
write them with --json-out), copied whole. A benchmark added later is picked up by its file
name; one that has not written a file is listed as missing. The criterion benchmarks expected are
those the sources declare (benches/*.rs: `bench_function` ids, `group/id` inside a
`benchmark_group`); one without an estimate is listed as missing. `--since UTC` (a timestamp
`YYYYmmddTHHMMSSZ`; `make bench` passes the time it started) keeps only the estimates and files
written at or after it, so a results file holds what one run measured, never an older run's figure.
`collect` writes the file and exits with status 1 when anything expected is missing. A file
without `since_utc` and `criterion_declared` (an older format) is refused by `tables` and `check`.

`tables` renders the Markdown tables from that file into the page, between the lines
`<!-- bench-tables:begin -->` and `<!-- bench-tables:end -->`; `check` fails when the page's
tables differ from what the results file renders (tests/python/test_docs.py runs it).
"""
import argparse
import datetime
import json
import os
import pathlib
import platform
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benches" / "results" / "bench.json"
PAGE = ROOT / "docs" / "performance.md"
BEGIN, END = "<!-- bench-tables:begin -->", "<!-- bench-tables:end -->"
#: What each criterion benchmark measures (the chapter's first column); an unknown id is listed
#: under its own name.
CRITERION_LABELS = {
    "rhs_flexible": "rhs, flexible (off-trim point)",
    "rhs_rigid": "rhs, rigid",
    "rhs_tangent_flexible": "rhs and its exact directional derivative (one dual-number pass)",
    "linearize_s10_2_flexible": "linearization, flexible, (S-10.2) stencil",
    "linearize_exact_flexible": "linearization, flexible, exact (13 dual-number passes)",
    "trim_rigid": "trim, rigid",
    "trim_flexible": "trim, flexible",
    "lqr_design_rigid": "LQR design, rigid (trim + linearization + CARE)",
    "lqr_design_flexible": "LQR design, flexible (trim + linearization + CARE)",
    "schedule/lqi_design_flexible": "LQI design, flexible",
    "schedule/schedule_design_default_grid": "LQI schedule design, default grid",
    "envelope/envelope_flexible_2911_points": "envelope map, flexible, 2911 points",
    "envelope/envelope_flexible_2911_points_with_lqr": "envelope map, flexible, 2911 points, with the LQR at each",
    "closed_loop/flexible_flexible_30s_h5ms": "30 s flexible closed loop, h = 5 ms, native",
    "closed_loop/campaign_fly_flexible_30s_mach7_8": "one campaign run as the native engine flies it (trim, set-up, 30 s loop; Mach 7.8 start)",
    "plant_dostep_5ms_direct": "plant DoStep 5 ms, flexible, called on the slave in Rust",
    "plant_dostep_5ms_c_abi": "plant DoStep 5 ms, flexible, through the exported C functions",
    "getreal_one_value_c_abi": "fmi2GetReal of one value, C ABI",
    "getreal_one_value_direct": "fmi2GetReal of one value, direct",
    "controller_dostep_flexible": "controller DoStep (LqrFlexible, with the SetReal of its 11 inputs)",
    "controller_design_at_init_flexible": "controller design at initialization (LqrFlexible)",
}
#: The Python benchmarks whose files the chapter expects (name: the command that writes one).
PYTHON_BENCHES = {
    "bench_fmpy_loop": "python examples/bench_fmpy_loop.py --json-out benches/results/bench_fmpy_loop-<UTC>.json",
    "bench_python": "python examples/bench_python.py --json-out benches/results/bench_python-<UTC>.json",
    "bench_lpv": "python examples/bench_lpv.py --json-out benches/results/bench_lpv-<UTC>.json",
    "bench_campaign": "python examples/bench_campaign.py --json-out benches/results/bench_campaign-<UTC>.json",
}
#: The benchmarks outside `make bench` (most of an hour): their newest file is taken whatever its
#: date (its table says when and at which commit it was measured), in a table of its own.
SEPARATE_BENCHES = {
    "bench_campaign_large": "make bench-campaign-large (python examples/bench_campaign.py --large 50000 "
                            "--json-out benches/results/bench_campaign_large-<UTC>.json)",
}
#: The keys a results file must have (`collect` writes them); an older file without them is refused.
REQUIRED = ("command", "since_utc", "criterion_declared", "collected_utc", "commit", "machine", "criterion", "python")
#: The keys a SEPARATE_BENCHES file must have: its table says when and at which commit it was
#: measured (it is taken whatever its date), so a file without them is refused, not shown as "?".
SEPARATE_REQUIRED = ("utc", "commit")


BENCH_SOURCES = ROOT / "benches"
GROUP = re.compile(r"let\s+mut\s+(\w+)\s*=\s*\w+\.benchmark_group\(\s*\"([^\"]+)\"")
FUNCTION = re.compile(r"(\w+)\.bench_function\(\s*\"([^\"]+)\"")


def declared_benchmarks(folder: pathlib.Path = BENCH_SOURCES) -> "list[str]":
    """The criterion ids the benchmark sources declare, in source order: `id` for
    `c.bench_function("id", ..)`, `group/id` for a function of `let mut g = c.benchmark_group("group")`
    (criterion's directory under target/criterion)."""
    out = []
    for src in sorted(folder.glob("*.rs")):
        groups: "dict[str, str]" = {}
        text = src.read_text()
        events = sorted([(m.start(), "g", m) for m in GROUP.finditer(text)] +
                        [(m.start(), "f", m) for m in FUNCTION.finditer(text)], key=lambda e: e[0])
        for _, kind, m in events:
            if kind == "g":
                groups[m.group(1)] = m.group(2)
            else:
                group = groups.get(m.group(1))
                out.append(f"{group}/{m.group(2)}" if group else m.group(2))
    return out


def stamp(when: datetime.datetime) -> str:
    return when.strftime("%Y%m%dT%H%M%SZ")


def git(*args: str) -> str:
    r = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else ""


def machine() -> dict:
    cpu = ""
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu or platform.processor(), "cores": os.cpu_count(), "os": platform.platform(),
            "load_average": list(os.getloadavg())}


def criterion(dirs: "list[pathlib.Path]", since: str = "") -> dict:
    """criterion's estimates under `dirs`, by id (`group/function` for a group's), written at or
    after `since` (a `YYYYmmddTHHMMSSZ` stamp; empty: all)."""
    out = {}
    for d in dirs:
        for est in sorted(d.glob("**/new/estimates.json")):
            bench = est.parent.parent.relative_to(d).as_posix()  # group/function for a group
            when = datetime.datetime.fromtimestamp(est.stat().st_mtime, datetime.timezone.utc)
            if stamp(when) < since:
                continue
            med = json.loads(est.read_text())["median"]
            out[bench] = {"median_ns": med["point_estimate"], "lower_ns": med["confidence_interval"]["lower_bound"],
                          "upper_ns": med["confidence_interval"]["upper_bound"],
                          "measured_utc": when.strftime("%Y-%m-%dT%H:%M:%SZ"), "source": str(d)}
    return out


def python_results(folder: pathlib.Path, since: str = "") -> dict:
    """The newest `<name>-<UTC>.json` of each Python benchmark in `folder` stamped at or after `since`
    (a benchmark of SEPARATE_BENCHES: its newest file, whatever its stamp)."""
    newest: dict = {}
    for f in sorted(folder.glob("*-*.json")):
        m = re.match(r"(.+)-(\d{8}T\d{6}Z)\.json$", f.name)
        fresh = m and (m.group(2) >= since or m.group(1) in SEPARATE_BENCHES)
        if fresh and (m.group(1) not in newest or m.group(2) > newest[m.group(1)][0]):
            newest[m.group(1)] = (m.group(2), f)
    return {name: {"file": f.name, "results": json.loads(f.read_text())} for name, (_, f) in sorted(newest.items())}


def separate_problems(python: dict) -> "list[str]":
    """The SEPARATE_BENCHES entries of `python` (a results file's "python") without their `utc` or
    `commit`, as messages naming the file and what it lacks."""
    bad = []
    for name in SEPARATE_BENCHES:
        if name in python:
            absent = [k for k in SEPARATE_REQUIRED if not python[name]["results"].get(k)]
            if absent:
                bad.append(f"{python[name]['file']}: no {', '.join(absent)} (the table of {name} says when and at "
                           f"which commit it was measured); rerun `{SEPARATE_BENCHES[name]}`")
    return bad


def collect(a: argparse.Namespace) -> int:
    dirs = [pathlib.Path(d) for d in (a.criterion or [ROOT / "target" / "criterion"])]
    if a.since and not re.fullmatch(r"\d{8}T\d{6}Z", a.since):
        raise SystemExit(f"--since: expected a UTC stamp YYYYmmddTHHMMSSZ, got {a.since!r}")
    data = {
        "command": " ".join(["python", "tools/bench_report.py", *sys.argv[1:]]),
        "benchmarks": "cargo bench --bench model --bench fmu; " + "; ".join(PYTHON_BENCHES.values()),
        "since_utc": a.since or None,
        "criterion_declared": declared_benchmarks(a.sources),
        "collected_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "commit": git("rev-parse", "HEAD"),
        "work_tree_clean": git("status", "--porcelain", "--untracked-files=no") == "",
        "machine": machine(),
        "criterion": criterion(dirs, a.since or ""),
        "python": python_results(a.python_results, a.since or ""),
    }
    bad = separate_problems(data["python"])
    if bad:
        raise SystemExit(f"{a.out} not written: " + "; ".join(bad))
    a.out.write_text(json.dumps(data, indent=1) + "\n")
    missing = [k for k in data["criterion_declared"] if k not in data["criterion"]]
    absent = [n for n in PYTHON_BENCHES if n not in data["python"]]
    print(f"wrote {a.out}: {len(data['criterion'])} criterion benchmarks, {len(data['python'])} Python benchmarks"
          + (f"; missing: {', '.join(missing + absent)}" if missing or absent else ""))
    if missing or absent:
        print(f"{a.out} is incomplete: rerun `make bench` (every benchmark of one run)", file=sys.stderr)
        return 1
    return 0


def load(path: pathlib.Path) -> dict:
    """The results file at `path`; one without the keys `collect` writes (since_utc,
    criterion_declared, ...) is refused: it predates them, and `make bench` writes a new one."""
    data = json.loads(path.read_text())
    absent = [k for k in REQUIRED if k not in data]
    if absent:
        raise SystemExit(f"{path}: not a results file of `bench_report.py collect` (no {', '.join(absent)}); "
                         f"run `make bench` to write one")
    bad = separate_problems(data["python"])
    if bad:
        raise SystemExit(f"{path}: incomplete: " + "; ".join(bad))
    return data


def fmt_ns(ns: float) -> str:
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


def fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return ", ".join(fmt(x) for x in v)
    return str(v)


def flatten(d: dict, prefix: str = "") -> "list[tuple[str, object]]":
    rows = []
    for k, v in d.items():
        if isinstance(v, dict):
            rows += flatten(v, f"{prefix}{k}.")
        else:
            rows.append((prefix + k, v))
    return rows


def render(data: dict) -> str:
    """The chapter's tables, from the results file alone."""
    m = data["machine"]
    lines = [
        f"Results file `benches/results/bench.json`: collected {data['collected_utc']} at commit "
        f"`{data['commit'][:12]}`{'' if data['work_tree_clean'] else ' (work tree not clean)'} on "
        f"{m['cpu']} ({m['cores']} cores; load average {fmt(m['load_average'])}), by `{data['command']}`.",
        "",
        "**Criterion** (`cargo bench --bench model --bench fmu`): the median and its 95 % interval.",
        "",
        "| what | benchmark | median | 95 % interval | measured (UTC) |",
        "|---|---|---|---|---|",
    ]
    crit = data["criterion"]
    declared = data["criterion_declared"]
    order = [k for k in CRITERION_LABELS if k in crit] + sorted(k for k in crit if k not in CRITERION_LABELS)
    for k in order:
        c = crit[k]
        lines.append(f"| {CRITERION_LABELS.get(k, k)} | `{k}` | {fmt_ns(c['median_ns'])} | "
                     f"{fmt_ns(c['lower_ns'])} .. {fmt_ns(c['upper_ns'])} | {c['measured_utc']} |")
    missing = [k for k in declared if k not in crit]
    if missing:
        lines += ["", "Not in this results file (rerun `make bench`): " + ", ".join(f"`{k}`" for k in missing) + "."]
    regular = {n: e for n, e in data["python"].items() if n not in SEPARATE_BENCHES}
    separate = {n: e for n, e in data["python"].items() if n in SEPARATE_BENCHES}
    for name, entry in list(regular.items()) + list(separate.items()):
        r = entry["results"]
        if name in SEPARATE_BENCHES:
            lines += ["", f"Not part of `make bench`, measured {r['utc']} at commit `{r['commit'][:12]}`:"]
        lines += ["", f"**{name}** (`{r.get('command', PYTHON_BENCHES.get(name, name))}`, file `{entry['file']}`):", "",
                  "| figure | value |", "|---|---|"]
        for k, v in flatten(r):
            if k != "command":
                lines.append(f"| `{k}` | {fmt(v)} |")
    absent = [n for n in PYTHON_BENCHES if n not in data["python"]]
    if absent:
        lines += ["", "No results file yet: " + "; ".join(f"`{PYTHON_BENCHES[n]}`" for n in absent) + "."]
    return "\n".join(lines)


def page_tables(page: pathlib.Path) -> "tuple[str, str, str]":
    text = page.read_text()
    head, rest = text.split(BEGIN + "\n", 1)
    body, tail = rest.split(END, 1)
    return head, body, tail


def tables(a: argparse.Namespace) -> None:
    head, _, tail = page_tables(a.page)
    a.page.write_text(head + BEGIN + "\n" + render(load(a.results)) + "\n" + END + tail)
    print(f"wrote the tables of {a.page} from {a.results}")


def check(a: argparse.Namespace) -> int:
    _, body, _ = page_tables(a.page)
    want = render(load(a.results)) + "\n"
    if body != want:
        print(f"{a.page}: the tables differ from {a.results}; run `python tools/bench_report.py tables`")
        return 1
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("collect")
    c.add_argument("--criterion", action="append", help="a criterion output directory (repeatable)")
    c.add_argument("--out", type=pathlib.Path, default=RESULTS)
    c.add_argument("--since", default="", help="keep only what was written at or after this UTC stamp")
    c.add_argument("--sources", type=pathlib.Path, default=BENCH_SOURCES, help="the criterion benchmarks' sources")
    c.add_argument("--python-results", type=pathlib.Path, default=ROOT / "benches" / "results",
                   help="the folder of the Python benchmarks' <name>-<UTC>.json files")
    for name in ("tables", "check"):
        s = sub.add_parser(name)
        s.add_argument("--results", type=pathlib.Path, default=RESULTS)
        s.add_argument("--page", type=pathlib.Path, default=PAGE)
    a = ap.parse_args()
    if a.cmd == "collect":
        return collect(a)
    if a.cmd == "tables":
        tables(a)
        return 0
    return check(a)


if __name__ == "__main__":
    sys.exit(main())
