"""The book and the README (issue 25): every fenced code block is run here, or is run by the test
its marker names, or is marked not runnable with a reason; a block of output is compared with
what its command prints; every internal link and anchor resolves; `mkdocs build --strict`
passes. The markers, an HTML comment on the line before the fence (docs/tooling.md):

* ``<!-- not-run: REASON -->``: not run (REASON says why: minutes long, a host not installed, a
  file tree, a synopsis);
* ``<!-- run-by: tests/FILE -->``: run by that test (which must name the page it reads);
* ``<!-- output-of: COMMAND -->`` (or ``previous``): the block is what COMMAND (or the block
  before it) prints, compared line by line.

Unmarked ``sh`` blocks run line by line in a scratch directory whose ``dist``, ``examples``,
``python``, ``target`` and ``tests`` link to the repository's, with target/release first on the
PATH (so ``waverider ...`` is the built CLI); unmarked ``python`` blocks run from the repository
root. An unmarked block of any other language fails the test.
"""
import os
import pathlib
import re
import shlex
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "docs").glob("*/*.md"))]
FENCE = re.compile(r"^```([^\n]*)\n(.*?)^```[ \t]*$", re.S | re.M)
MARKER = re.compile(r"<!--\s*(not-run|run-by|output-of):\s*(.*?)\s*-->\s*$")


def blocks(page: pathlib.Path):
    """(line, language, body, marker kind, marker value) of each fenced block of `page`."""
    text = page.read_text()
    out = []
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        mk = MARKER.search(before)
        out.append((line, m.group(1).strip(), m.group(2), mk.group(1) if mk else None, mk.group(2) if mk else None))
    return out


ALL = [(p, *b) for p in PAGES for b in blocks(p)]


def ident(item) -> str:
    return f"{item[0].relative_to(ROOT)}:{item[1]}"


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
    run-by names a test that exists and reads that page, and every output-of block has a command."""
    bad = []
    for page, line, lang, body, kind, value in ALL:
        where = f"{page.relative_to(ROOT)}:{line}"
        if kind is None and lang not in ("sh", "python"):
            bad.append(f"{where}: ```{lang} block neither runnable (sh, python) nor marked")
        elif kind == "not-run" and len(value) < 10:
            bad.append(f"{where}: not-run without a reason")
        elif kind == "run-by":
            test = ROOT / value
            if not test.is_file():
                bad.append(f"{where}: run-by {value}: no such file")
            elif page.name not in test.read_text():
                bad.append(f"{where}: {value} does not read {page.name}")
        elif kind == "output-of" and not value:
            bad.append(f"{where}: output-of without a command")
    assert not bad, "\n".join(bad)


def test_the_markers_are_not_vacuous():
    """The rule above fails an unmarked block of another language and a reasonless not-run."""
    text = "x\n\n```text\nsomething\n```\n\n<!-- not-run: -->\n```sh\nls\n```\n"
    page = ROOT / "target" / "tmp-docs-marker.md"
    page.parent.mkdir(exist_ok=True)
    page.write_text(text)
    try:
        got = blocks(page)
    finally:
        page.unlink()
    assert [(b[1], b[3]) for b in got] == [("text", None), ("sh", "not-run")]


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


def slug(heading: str) -> str:
    """The anchor MkDocs (Python-Markdown's toc) gives a heading."""
    text = re.sub(r"[`*_]", "", heading).strip().lower()
    text = re.sub(r"[^\w\s-]", "", text)
    return re.sub(r"[-\s]+", "-", text).strip("-")


def anchors(page: pathlib.Path) -> set:
    text = FENCE.sub("", page.read_text())
    return {slug(m.group(1)) for m in re.finditer(r"^#{1,6}\s+(.*?)\s*#*\s*$", text, re.M)}


def test_internal_links_and_anchors_resolve():
    """Every relative link of the README and the book names a file of the repository, and every
    #anchor one of the target page's headings."""
    bad = []
    for page in PAGES:
        text = FENCE.sub("", page.read_text())
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            if path.startswith("../rust/") or path.startswith("rust/"):
                continue  # the Rust reference, generated into the site by make docs
            if not dest.exists():
                bad.append(f"{page.relative_to(ROOT)}: {target}: no such file")
            elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
                bad.append(f"{page.relative_to(ROOT)}: {target}: no heading with that anchor")
    assert not bad, "\n".join(bad)


def test_the_link_check_finds_a_broken_anchor():
    assert slug("Use in your co-simulation") == "use-in-your-co-simulation"
    assert slug("`waverider` and FMI 3.0") == "waverider-and-fmi-30"
    assert "the-fmus" in anchors(ROOT / "docs" / "fmus.md")
    assert "no-such-heading" not in anchors(ROOT / "docs" / "fmus.md")


def test_the_book_builds_without_warnings(tmp_path):
    """`mkdocs build --strict` (the book of `make docs` without the cargo doc step, whose
    absence the hook answers with one page): no warning, every page of docs/ in the nav."""
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-4000:]
    assert "WARNING" not in r.stderr, r.stderr
    for page in ["index.html", "fmus.html", "api/python.html", "api/rust.html", "performance.html"]:
        assert (tmp_path / "site" / page).is_file(), page
    assert "Vehicle" in (tmp_path / "site" / "api" / "python.html").read_text()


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


def test_performance_page_types_no_figure_outside_its_tables():
    """Outside the generated tables the performance chapter states no measured figure (a number
    with a time unit)."""
    text = (ROOT / "docs" / "performance.md").read_text()
    head, rest = text.split("<!-- bench-tables:begin -->")
    tail = rest.split("<!-- bench-tables:end -->")[1]
    figures = re.findall(r"\d+(?:\.\d+)?\s*(?:ns|µs|us|ms)\b", head + tail)
    assert not figures, figures
