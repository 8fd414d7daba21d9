"""The book and the README (issue 25): every fenced code block is run here, or is run by the test
its marker names, or is marked not runnable with a reason; a block of output is compared with
what its command prints; every internal link and anchor resolves; `mkdocs build --strict`
passes. The markers, an HTML comment on the line before the fence (docs/tooling.md):

* ``<!-- not-run: REASON -->``: not run (REASON says why: minutes long, a host not installed, a
  file tree, a synopsis);
* ``<!-- run-by: tests/FILE block=ID -->``: run by that test, which reads the block by its id
  (``docblocks.block(PAGE, ID)``; tests/tracking.rs by the same rule): the file must name the
  page and the id;
* ``<!-- output-of: COMMAND -->`` (or ``previous``): the block is what COMMAND (or the block
  before it) prints, compared line by line.

Unmarked ``sh`` blocks run line by line in a scratch directory whose ``dist``, ``examples``,
``python``, ``target`` and ``tests`` link to the repository's, with target/release first on the
PATH (so ``waverider ...`` is the built CLI); unmarked ``python`` blocks run from the repository
root. An unmarked block of any other language fails the test. Fences are found as MkDocs finds
them: backticks or tildes, indented (in a list) or not (tests/python/docblocks.py); anchors are
the ids Python-Markdown's toc extension gives the headings, configured as mkdocs.yml configures it.
"""
import inspect
import json
import os
import pathlib
import re
import subprocess
import sys

import markdown
import pytest
import yaml

from docblocks import ROOT, blocks, run_by, without_blocks

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "docs").glob("*/*.md"))]
ALL = [(p, *b[:5]) for p in PAGES for b in blocks(p)]


def ident(item) -> str:
    return f"{item[0].relative_to(ROOT)}:{item[1]}"


def rel(page: pathlib.Path) -> str:
    """`page` as tests name it: its path from the repository root (its name outside the repository)."""
    try:
        return page.resolve().relative_to(ROOT).as_posix()
    except ValueError:
        return page.name


#: A not-run "reason" that only says the block is not checked: not a reason why it cannot run.
NO_REASON = re.compile(r"not (?:compared|checked|tested|verified)|as printed|no test|output of the command", re.I)


def reads_block(src: str, page: str, block_id: str) -> bool:
    """Whether the test source `src` reads block `block_id` of `page` the way the block is then run
    or compared: a Python test calls ``block("PAGE", "ID")`` (docblocks.block), the Rust one
    ``doc_block("ID")`` over an ``include_str!`` of the page; naming the id anywhere else is not
    enough."""
    q = r"[\"']"
    if re.search(rf"block\(\s*{q}{re.escape(page)}{q}\s*,\s*{q}{re.escape(block_id)}{q}\s*\)", src):
        return True
    return (re.search(rf'include_str!\("\.\./{re.escape(page)}"\)', src) is not None
            and re.search(rf'doc_block\("{re.escape(block_id)}"\)', src) is not None)


def marker_problems(pages) -> "list[str]":
    """What is wrong with the blocks of `pages`: an unmarked block of a language that is not run
    here, a not-run without a reason, a run-by without a block id or naming a test that does not
    exist or does not name the page and the block's id, an output-of without a command."""
    bad = []
    for page in pages:
        for b in blocks(page):
            where = f"{rel(page)}:{b.line}"
            if b.kind is None and b.lang not in ("sh", "python"):
                bad.append(f"{where}: ```{b.lang} block neither runnable (sh, python) nor marked")
            elif b.kind == "not-run" and len(b.value) < 10:
                bad.append(f"{where}: not-run without a reason")
            elif b.kind == "not-run" and NO_REASON.search(b.value):
                bad.append(f"{where}: not-run: {b.value!r} says that the block is not checked, not why it "
                           "cannot run (a host not installable here, minutes long, a file tree, placeholders)")
            elif b.kind == "run-by":
                name, block_id = run_by(b.value)
                test = ROOT / name
                if block_id is None:
                    bad.append(f"{where}: run-by {b.value}: no block=ID for the test to read the block by")
                elif not test.is_file():
                    bad.append(f"{where}: run-by {name}: no such file")
                else:
                    src = test.read_text()
                    if rel(page) not in src:
                        bad.append(f"{where}: {name} does not read {rel(page)}")
                    if not reads_block(src, rel(page), block_id):
                        bad.append(f"{where}: {name} does not read block {block_id!r}")
            elif b.kind == "output-of" and not b.value:
                bad.append(f"{where}: output-of without a command")
    return bad


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    d = tmp_path_factory.mktemp("docs")
    for name in ["dist", "examples", "python", "target", "tests"]:
        (d / name).symlink_to(ROOT / name)
    (d / "docs" / "figures").mkdir(parents=True)
    return d


def sh_env() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{ROOT / 'target' / 'release'}{os.pathsep}{pathlib.Path(sys.executable).parent}{os.pathsep}{env['PATH']}"
    env.setdefault("WAVERIDER_PYTHON", sys.executable)
    env["MPLBACKEND"] = "Agg"
    return env


def run_sh(body: str, cwd: pathlib.Path) -> str:
    """Each command line of `body` (comments stripped), as printed; the joined stdout."""
    out = []
    for raw in body.splitlines():
        line = raw.split("  #", 1)[0].strip() if not raw.lstrip().startswith("#") else ""
        if not line:
            continue
        r = subprocess.run(["bash", "-c", line], cwd=cwd, env=sh_env(), capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, f"{line!r} exited {r.returncode}: {r.stderr[-2000:]}"
        out.append(r.stdout)
    return "".join(out)


def run_python(body: str, name: str) -> str:
    """`body` run as a script from the repository root; its stdout."""
    r = subprocess.run([sys.executable, "-c", body], cwd=ROOT, env=sh_env(), capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, f"{name}: {r.stderr[-3000:]}"
    return r.stdout


def test_every_block_is_run_or_marked():
    """Each block has a runnable language or a marker, every not-run marker gives a reason, every
    run-by names a test that exists and reads that block of that page, and every output-of block
    has a command."""
    bad = marker_problems(PAGES)
    assert not bad, "\n".join(bad)


NEGATIVE = """# A page

1. A list item with a block indented like its text:

   ```text
   indented, unmarked
   ```

~~~text
a tilde fence, unmarked
~~~

<!-- not-run: -->
```sh
ls
```

<!-- run-by: tests/python/test_docs.py -->
```sh
ls
```

<!-- run-by: tests/python/docblocks.py block=no-such-block-id -->
```sh
ls
```

<!-- not-run: the output as printed here; not compared by a test -->
```text
x
```

<!-- not-run: a synopsis, not a command -->
````text
```
a fence inside a longer fence
```
````

```python
print("unmarked python is run")
```
"""


def test_the_marker_check_reports_what_it_must(tmp_path):
    """Negative control: an unmarked block in a list and one in a tilde fence, a reasonless
    not-run, a run-by without a block id and one whose test does not read that id are reported;
    a marked block holding a shorter fence, and an unmarked python block, are not."""
    page = tmp_path / "negative.md"
    page.write_text(NEGATIVE)
    got = blocks(page)
    assert [(b.line, b.lang, b.kind) for b in got] == [
        (5, "text", None), (9, "text", None), (14, "sh", "not-run"), (19, "sh", "run-by"),
        (24, "sh", "run-by"), (29, "text", "not-run"), (34, "text", "not-run"), (40, "python", None)]
    assert got[0].body == "indented, unmarked\n" and got[6].body == "```\na fence inside a longer fence\n```\n"
    bad = marker_problems([page])
    assert [b.split(": ", 1)[0] for b in bad] == ["negative.md:5", "negative.md:9", "negative.md:14",
                                                  "negative.md:19", "negative.md:24", "negative.md:24",
                                                  "negative.md:29"], bad
    assert "neither runnable" in bad[0] and "neither runnable" in bad[1] and "without a reason" in bad[2]
    assert "no block=ID" in bad[3] and "does not read negative.md" in bad[4] and "does not read block" in bad[5]
    assert "not why it cannot run" in bad[6]
    # a test that names the page and the id but does not read the block by them is not enough
    assert not reads_block('PAGE = "README.md"  # block lua-loop', "README.md", "lua-loop")
    assert reads_block('docblocks.block("README.md", "lua-loop")', "README.md", "lua-loop")
    assert reads_block('const R: &str = include_str!("../docs/envelope.md");\n doc_block("x")', "docs/envelope.md", "x")


RUNNABLE = [b for b in ALL if b[4] is None and b[2] in ("sh", "python")]


@pytest.mark.parametrize("item", RUNNABLE, ids=[ident(b) for b in RUNNABLE])
def test_block_runs(item, scratch):
    """The block runs as printed (and, where the next block is its output, prints it)."""
    page, line, lang, body, _, _ = item
    out = run_sh(body, scratch) if lang == "sh" else run_python(body, f"{page.name}:{line}")
    following = [b for b in ALL if b[0] == page and b[1] > line]
    if following and following[0][4] == "output-of" and following[0][5] == "previous":
        assert out.strip().splitlines() == following[0][3].strip().splitlines(), f"{page.name}:{line}"


OUTPUTS = [b for b in ALL if b[4] == "output-of" and b[5] != "previous"]


@pytest.mark.parametrize("item", OUTPUTS, ids=[ident(b) for b in OUTPUTS])
def test_output_block_is_what_its_command_prints(item, scratch):
    """The printed output (with its figures) is what the command prints today."""
    page, line, _, body, _, command = item
    out = run_sh(command, scratch)
    assert out.strip().splitlines() == body.strip().splitlines(), f"{page.name}:{line}: `{command}` prints\n{out}"


def markdown_of_the_book() -> markdown.Markdown:
    """Python-Markdown as MkDocs runs it for this book: its built-in extensions (toc, tables,
    fenced_code) and mkdocs.yml's markdown_extensions with their configuration, so that a
    heading's anchor is the one the toc extension (its slugify, as configured) gives it in the site,
    duplicates numbered as there (`_1`, `_2`)."""
    cfg = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    names, configs = ["toc", "tables", "fenced_code"], {}
    for ext in cfg.get("markdown_extensions", []):
        name, conf = next(iter(ext.items())) if isinstance(ext, dict) else (ext, {})
        if name not in names:
            names.append(name)
        configs[name] = conf or {}
    return markdown.Markdown(extensions=names, extension_configs=configs)


def anchors(page: pathlib.Path) -> set:
    """The ids of `page`'s headings in the built site."""
    md = markdown_of_the_book()
    md.convert(page.read_text())
    ids, todo = set(), list(md.toc_tokens)
    while todo:
        tok = todo.pop()
        ids.add(tok["id"])
        todo += tok["children"]
    return ids


def link_problems(pages) -> "list[str]":
    """Every relative link of `pages` (outside code blocks) that names no file, or whose #anchor is
    no heading of its target page."""
    bad = []
    cache: dict = {}
    for page in pages:
        text = without_blocks(page.read_text())
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            if path.startswith("../rust/") or path.startswith("rust/"):
                continue  # the Rust reference, generated into the site by make docs
            dest = (page.parent / path).resolve() if path else page.resolve()
            if not dest.exists():
                bad.append(f"{rel(page)}: {target}: no such file")
            elif anchor and dest.suffix == ".md":
                if dest not in cache:
                    cache[dest] = anchors(dest)
                if anchor not in cache[dest]:
                    bad.append(f"{rel(page)}: {target}: no heading with that anchor")
    return bad


def test_internal_links_and_anchors_resolve():
    """Every relative link of the README and the book names a file of the repository, and every
    #anchor one of the target page's headings, as MkDocs names them (the book's own build checks
    its pages too; the README and docs/README.md are outside the site, so this check is theirs)."""
    bad = link_problems(PAGES)
    assert not bad, "\n".join(bad)


def test_the_link_check_reports_a_broken_anchor(tmp_path):
    """Negative control: a link to a heading that does not exist, to a file that does not exist,
    and a duplicate heading's first id are reported; MkDocs' own ids (punctuation dropped, code
    spans kept as text, the second of two equal headings `_1`) are found; a link inside a code
    block is not a link."""
    (tmp_path / "other.md").write_text("# `waverider` and FMI 3.0\n\n## Twice\n\n## Twice\n")
    page = tmp_path / "page.md"
    page.write_text("# Page\n\n[ok](other.md#waverider-and-fmi-30) [ok](other.md#twice_1) [ok](#page)\n"
                    "[bad](other.md#no-such-heading) [bad](missing.md) [bad](other.md#twice_2)\n\n"
                    "```text\n[not a link](nowhere.md)\n```\n")
    assert anchors(tmp_path / "other.md") == {"waverider-and-fmi-30", "twice", "twice_1"}
    bad = link_problems([page])
    assert bad == ["page.md: other.md#no-such-heading: no heading with that anchor",
                   "page.md: missing.md: no such file",
                   "page.md: other.md#twice_2: no heading with that anchor"], bad


def not_exported(package) -> "list[str]":
    """The functions and classes of the package `waverider` (defined in it or one of its modules,
    `waverider.margins` from `waverider.robustness` say) bound at its top level under a public
    name but missing from its `__all__`."""
    return sorted(n for n, obj in vars(package).items()
                  if not n.startswith("_")
                  and (inspect.isclass(obj) or inspect.isfunction(obj) or inspect.isbuiltin(obj))
                  and str(getattr(obj, "__module__", "")).startswith("waverider") and n not in package.__all__)


def test_the_export_checks_catch_a_missing_name():
    """Negative control of the book's test: a function bound at the top level but left out of
    `__all__` is reported (a module, a private name and one in `__all__` are not)."""
    import types
    import waverider
    fake = types.ModuleType("waverider")
    fake.__all__ = ["simulate"]
    fake.simulate, fake.margins, fake._private, fake.json = waverider.simulate, waverider.margins, waverider.lpv, json
    assert not_exported(fake) == ["margins"]


def test_the_book_builds_without_warnings(tmp_path):
    """`mkdocs build --strict` (the book of `make docs` without the cargo doc step, whose
    absence the hook answers with one page): no warning, every page of docs/ in the nav."""
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-4000:]
    assert "WARNING" not in r.stderr, r.stderr
    for page in ["index.html", "fmus.html", "api/python.html", "api/rust.html", "performance.html"]:
        assert (tmp_path / "site" / page).is_file(), page
    ids = set(re.findall(r'id="([^"]+)"', (tmp_path / "site" / "api" / "python.html").read_text()))
    import waverider
    assert not_exported(waverider) == [], "public names of waverider missing from waverider.__all__"
    # each under its own top-level id (mkdocstrings shows the names of `__all__` as members of
    # `::: waverider`; `waverider.robustness.margins` alone would not be the name a user imports)
    assert [n for n in waverider.__all__ if f"waverider.{n}" not in ids] == [], "waverider.__all__ not in the reference"
    vehicle = {"trim", "linearize", "lqr", "rhs", "rhs_batch", "outputs", "intermediates", "modes", "statespace"}
    assert {f"waverider._native.Vehicle.{m}" for m in vehicle - {"modes", "statespace"}} <= ids
    assert {"waverider.Vehicle.modes", "waverider.Vehicle.statespace", "waverider._native.Trim.x",
            "waverider._native.Lqr.K", "waverider.robustness.margins", "waverider.robustness.lpv",
            "waverider.margins", "waverider.lpv", "waverider.ls_ref", "waverider.fmu", "waverider.campaign"} <= ids


def test_the_native_stubs_carry_the_runtime_docstrings():
    """python/waverider/_native.pyi's docstrings (what the Python reference shows) are the native
    module's own `__doc__`, item by item (tools/pyi_docs.py copies them); an item of the stub with a
    differing or missing docstring fails, and so does a changed stub; a member of the module (or a
    public member of one of its classes) missing from the stub fails too."""
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import pyi_docs
    finally:
        sys.path.pop(0)
    from waverider import _native
    text = pyi_docs.STUB.read_text()
    assert pyi_docs.mismatches(text, _native) == []
    assert pyi_docs.rewrite(text, _native) == text
    names = [n for n, _ in pyi_docs.stub_items(__import__("ast").parse(text))]
    assert {"Vehicle.trim", "Vehicle.rhs_batch", "Trim.x", "Lqr.K", "ModelError", "validate_run"} <= set(names)
    changed = text.replace('"""Flight Mach number."""', '"""Flight Mach number (stale)."""')
    assert changed != text and pyi_docs.mismatches(changed, _native) == ["Trim.mach: the stub's docstring differs from the runtime __doc__"]
    # every member of the module (and of its classes) is in the stub: the module itself is walked
    assert pyi_docs.missing(text, _native) == []
    tree = __import__("ast").parse(text)
    lines = text.split("\n")
    nodes = dict(pyi_docs.stub_items(tree))
    cut = [nodes["validate_run"], nodes["Vehicle.lqr"]] + [n for n in tree.body if getattr(n, "target", None)
                                                         and getattr(n.target, "id", "") == "DEFAULTS"]
    for node in sorted(cut, key=lambda n: n.lineno, reverse=True):
        first = min([node.lineno] + [d.lineno for d in getattr(node, "decorator_list", [])])
        del lines[first - 1:node.end_lineno]
    lacking = "\n".join(lines) + "\ndef gone() -> None: ...\n"
    assert pyi_docs.missing(lacking, _native) == [
        "DEFAULTS: in the native module, missing from the stub",
        "Vehicle.lqr: in the native module, missing from the stub",
        "validate_run: in the native module, missing from the stub",
        "gone: in the stub, not in the native module"]


def test_performance_tables_equal_their_results_file(tmp_path):
    """docs/performance.md's tables are what tools/bench_report.py renders from the results file
    they cite (benches/results/bench.json), and the check fails when a figure differs."""
    tool = [sys.executable, str(ROOT / "tools" / "bench_report.py")]
    r = subprocess.run([*tool, "check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    import json
    data = json.loads((ROOT / "benches" / "results" / "bench.json").read_text())
    assert data["commit"] and data["machine"]["cores"] and data["collected_utc"] and data["command"]
    first = next(iter(data["criterion"]))
    data["criterion"][first]["median_ns"] *= 1.5
    changed = tmp_path / "bench.json"
    changed.write_text(json.dumps(data))
    r = subprocess.run([*tool, "check", "--results", str(changed)], capture_output=True, text=True)
    assert r.returncode == 1, r.stdout


#: The pages whose prose (outside code blocks and generated tables) types no measured figure,
#: with the settings they may name: a time with its unit (a step size is a setting, not a figure),
#: or a number right after "measured".
#: Every chapter but the changelog, with the times it may type: settings (the 5 ms step, an
#: experiment's segment times, a poll period), targets the issues set, and values a named test
#: asserts (0.320 s: the rigid loop's Discard, test_omsimulator/test_cosim; fmi.md's retried step,
#: test_fmi3::test_discard_mid_run_retry_with_a_smaller_step, test_tracking_fmus' Command grids).
FIGURE_FREE = {
    "docs/performance.md": set(),
    "docs/model.md": {"5 ms"},
    "docs/actuators.md": {"5 ms", "0.005 s"},
    "docs/campaigns.md": {"0.2 s"},
    "docs/cli.md": {"10 ms"},
    "docs/cosim.md": {"5 ms", "0.320 s"},
    "docs/envelope.md": {"5 ms", "50 ms", "0.32 s"},
    "docs/fmi-ls-ref.md": {"0.2 s", "0.5 s", "0.6 s"},
    "docs/fmi.md": {"5 ms", "0.85 s", "0.05 s", "0.01 s", "0.25 s", "0.3 s", "1.2 s"},
    "docs/fmus.md": {"5 ms"},
    "docs/python.md": {"5 ms", "2 µs", "60 ms", "0.3 ms"},
    "docs/verification.md": {"5 ms", "10 ms"},
    "docs/index.md": set(), "docs/layout.md": set(), "docs/tooling.md": set(), "docs/README.md": set(),
    "README.md": {"5 ms"},
}
FIGURE = re.compile(r"\d+(?:\.\d+)?\s*(?:ns|µs|us|ms)\b|\d+\.\d+\s*s\b|\b(?i:measured):?\s+[-−]?\d")


def typed_figures(text: str, allowed: "set[str]") -> "list[str]":
    """The measured figures typed in the prose of `text` (its code blocks and generated tables left out)."""
    prose = GENERATED.sub("", without_blocks(text))
    return [f for f in FIGURE.findall(prose) if f not in allowed]


@pytest.mark.parametrize("page", sorted(FIGURE_FREE))
def test_pages_type_no_figure_outside_their_tables(page):
    """Outside the generated tables and the compared blocks, no chapter but the changelog states a
    measured figure (issue 25): a figure comes from a results file, `waverider paper`, or a block
    whose output a test compares. Every page of the book is listed (the test below)."""
    assert typed_figures((ROOT / page).read_text(), FIGURE_FREE[page]) == []


def test_every_page_is_checked_for_typed_figures():
    """No page escapes the figure check: every docs/*.md but the changelog is in FIGURE_FREE."""
    pages = {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")} - {"docs/changelog.md"}
    assert pages <= set(FIGURE_FREE), sorted(pages - set(FIGURE_FREE))


def test_the_figure_check_finds_a_typed_figure():
    """Negative control: a typed timing and a "measured" number are found; the same inside a code
    block or a generated table, and an allowed setting, are not."""
    text = ("takes 25 ms of the 0.0571 s (measured: 4.1 s at 400)\n\n```text\n3 ms\n```\n"
            "<!-- bench-tables:begin -->\n7 ms\n<!-- bench-tables:end -->\nat the 5 ms step\n")
    assert typed_figures(text, {"5 ms"}) == ["25 ms", "0.0571 s", "measured: 4"]


def test_every_declared_benchmark_has_its_label():
    """The chapter's labels are keyed by the ids criterion writes (group/id inside a group): the
    ids the benchmark sources declare, no more, no fewer."""
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import bench_report
    finally:
        sys.path.pop(0)
    declared = bench_report.declared_benchmarks()
    assert "schedule/lqi_design_flexible" in declared and "rhs_rigid" in declared
    assert sorted(declared) == sorted(bench_report.CRITERION_LABELS)


def estimate(folder: pathlib.Path, bench: str, median: float, mtime: float) -> None:
    est = folder / bench / "new" / "estimates.json"
    est.parent.mkdir(parents=True)
    ci = {"lower_bound": 0.9 * median, "upper_bound": 1.1 * median}
    est.write_text(json.dumps({"median": {"point_estimate": median, "confidence_interval": ci}}))
    os.utime(est, (mtime, mtime))


def test_collect_keeps_what_one_run_measured(tmp_path):
    """`bench_report.py collect` on a synthetic criterion directory and results folder: a grouped
    benchmark is keyed group/id, an estimate or a Python file older than --since is left out (and
    listed as missing by the tables), the newest file of each benchmark is taken, and the tables
    render from the file alone."""
    crit, res, srcs = tmp_path / "criterion", tmp_path / "results", tmp_path / "benches"
    srcs.mkdir()
    (srcs / "a.rs").write_text('fn f(c: &mut Criterion) {\n    c.bench_function("fresh", |b| b.iter(|| 1));\n'
                               '    let mut g = c.benchmark_group("grp");\n    g.bench_function("inner", |b| b.iter(|| 1));\n'
                               '    c.bench_function("stale", |b| b.iter(|| 1));\n}\n')
    new, old = 1_900_000_000.0, 1_800_000_000.0  # 2030-03-17, 2027-01-15 (UTC)
    estimate(crit, "fresh", 1500.0, new)
    estimate(crit, "grp/inner", 2.5e6, new)
    estimate(crit, "stale", 10.0, old)
    res.mkdir()
    for name, val in [("bench_python-20300101T000000Z", 1.0), ("bench_python-20300102T000000Z", 2.0),
                      ("bench_lpv-20200101T000000Z", 3.0)]:
        (res / f"{name}.json").write_text(json.dumps({"command": "x", "figures": {"f": val}}))
    stamped = {"command": "x", "utc": "2020-01-01T00:00:00Z", "commit": "0123456789abcdef", "figures": {"f": 4.0}}
    (res / "bench_campaign_large-20200101T000000Z.json").write_text(json.dumps(stamped))
    out = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "bench_report.py"), "collect", "--criterion", str(crit),
                        "--since", "20290101T000000Z", "--sources", str(srcs), "--python-results", str(res),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 1 and "incomplete: rerun `make bench`" in r.stderr, r.stderr
    data = json.loads(out.read_text())
    assert data["criterion_declared"] == ["fresh", "grp/inner", "stale"]
    assert sorted(data["criterion"]) == ["fresh", "grp/inner"]
    assert data["criterion"]["grp/inner"]["median_ns"] == 2.5e6
    # the large campaign (not part of `make bench`) is taken whatever its date, under its own name
    assert list(data["python"]) == ["bench_campaign_large", "bench_python"]
    assert data["python"]["bench_python"]["file"] == "bench_python-20300102T000000Z.json"
    assert "missing: stale, bench_fmpy_loop, bench_lpv, bench_campaign" in r.stdout, r.stdout
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import bench_report
    finally:
        sys.path.pop(0)
    text = bench_report.render(data)
    assert "| grp/inner | `grp/inner` | 2.5 ms | 2.25 ms .. 2.75 ms |" in text
    assert "| `figures.f` | 2 |" in text
    assert "Not in this results file (rerun `make bench`): `stale`." in text
    assert "Not part of `make bench`, measured 2020-01-01T00:00:00Z at commit `0123456789ab`:" in text
    assert text.index("**bench_python**") < text.index("**bench_campaign_large**")
    # a large campaign's file without its date or commit is refused (by collect, and in a results file)
    unstamped = {k: v for k, v in stamped.items() if k != "commit"}
    (res / "bench_campaign_large-20200101T000000Z.json").write_text(json.dumps(unstamped))
    out.unlink()
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "bench_report.py"), "collect", "--criterion", str(crit),
                        "--since", "20290101T000000Z", "--sources", str(srcs), "--python-results", str(res),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode != 0 and not out.exists(), r.stderr
    assert "bench_campaign_large-20200101T000000Z.json: no commit" in r.stderr, r.stderr
    undated = json.loads(json.dumps(data))
    del undated["python"]["bench_campaign_large"]["results"]["utc"]
    (tmp_path / "undated.json").write_text(json.dumps(undated))
    refused = subprocess.run([sys.executable, str(ROOT / "tools" / "bench_report.py"), "check", "--results",
                              str(tmp_path / "undated.json")], capture_output=True, text=True)
    assert refused.returncode != 0 and "undated.json: incomplete: bench_campaign_large-20200101T000000Z.json: no utc" \
        in refused.stderr, refused.stderr
    assert "rerun `make bench-campaign-large" in refused.stderr
    older = dict(data)
    del older["since_utc"], older["criterion_declared"]
    (tmp_path / "older.json").write_text(json.dumps(older))
    refused = subprocess.run([sys.executable, str(ROOT / "tools" / "bench_report.py"), "check", "--results",
                              str(tmp_path / "older.json")], capture_output=True, text=True)
    assert refused.returncode != 0 and "no since_utc, criterion_declared" in refused.stderr, refused.stderr
    assert "run `make bench`" in refused.stderr
    bad = subprocess.run([sys.executable, str(ROOT / "tools" / "bench_report.py"), "collect", "--since", "yesterday",
                          "--out", str(out)], capture_output=True, text=True)
    assert bad.returncode != 0 and "--since: expected a UTC stamp" in bad.stderr


HISTORY = re.compile(r"\b20\d\d-\d\d-\d\d|\bthis session\b|\b\d\d:\d\d(?::\d\d)? UTC\b|\bload(?: average)? (?:of )?\d")
GENERATED = re.compile(r"<!-- ([a-z-]+):begin -->.*?<!-- \1:end -->", re.S)


def history_in(text: str) -> "list[str]":
    """The dated-history phrases of `text` outside its generated tables: a date, a clock time in
    UTC, "this session", a load average (the marks of a measurement diary)."""
    return HISTORY.findall(GENERATED.sub("", text))


def test_dated_history_is_only_in_the_changelog():
    """The README and the chapters carry no dated history or measurement diary (issue 25): those
    live in the changelog; the generated tables (between their begin/end markers) record their
    own dates. The rule finds such phrases in a sample, and none outside the changelog."""
    assert history_in("measured 2026-12-16 at 21:05 UTC, load 4.8, this session") == [
        "2026-12-16", "21:05 UTC", "load 4", "this session"]
    assert history_in("<!-- bench-tables:begin -->\ncollected 2026-12-23\n<!-- bench-tables:end -->") == []
    bad = {rel(p): history_in(p.read_text()) for p in PAGES if p.name != "changelog.md"}
    assert not any(bad.values()), {k: v for k, v in bad.items() if v}
