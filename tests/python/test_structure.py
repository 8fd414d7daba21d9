"""The house (issue 23): the import circles among the project's own modules (none but the known
one), no source file over 800 lines outside generated code and tests, and what a user sees
unchanged by a move (tools/snapshot.py against tests/data/snapshot.json)."""
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
MAX_LINES = 800


#: The import circles left (issue 23 stays open on them): the FMI description tables that build.rs
#: generates (src/fmi/generated.rs includes them) name each slave's `resolve` and `Var`, and each
#: slave reads its table's INFO. Any other circle fails this test, and so does this one's removal
#: (then the list is emptied, which is the issue's done-criterion).
def test_no_import_circle():
    """tools/import_cycles.py: no two modules import each other, directly or through others (Rust
    `use` and paths, Python `import`; the generated FMI tables included from OUT_DIR count)."""
    out = subprocess.run([sys.executable, str(ROOT / "tools/import_cycles.py")], capture_output=True, text=True)
    found = [line for line in out.stdout.splitlines() if line.startswith("circle")]
    assert found == [], out.stdout + out.stderr
    assert out.returncode == 0, out.stdout + out.stderr


def test_the_circle_checker_reads_rust_as_the_compiler_does(tmp_path):
    """The Rust paths the checker follows: a child module named by its bare name in a body, a
    `super::` inside an inline module (which stays in the file), a glob re-export (`pub use
    x::*`) followed to the module defining the name, and a macro invoked by its path."""
    sys.path.insert(0, str(ROOT / "tools"))
    import import_cycles

    src = tmp_path / "src"
    (src / "m").mkdir(parents=True)
    (src / "lib.rs").write_text("pub mod a;\npub mod m;\npub mod g;\npub mod h;\n")
    # a names its child-like sibling only through a body path; an inline module's super:: is a
    (src / "a.rs").write_text(
        "pub fn f() { crate::m::inner::g(); }\n"
        "mod inline { use super::f; pub fn k() { f() } }\n"
    )
    (src / "m/mod.rs").write_text("pub mod inner;\npub use inner::*;\npub fn call() { inner::g(); }\n")
    (src / "m/inner.rs").write_text("pub fn g() { crate::g::mac!(); }\npub fn item() {}\n")
    (src / "g.rs").write_text("macro_rules! mac { () => {} }\npub(crate) use mac;\n")
    (src / "h.rs").write_text("pub fn h() { crate::m::item(); }\n")
    (src / "lib.rs").write_text("pub mod a;\npub mod m;\npub mod g;\npub mod h;\npub mod k;\npub mod b;\n")
    (src / "k.rs").write_text("use crate::m::*;\n")  # a glob import names the module itself
    (src / "b.rs").write_text("mod c;\npub fn f() { c::g() }\n")  # a bare child path only
    (src / "b").mkdir()
    (src / "b/c.rs").write_text("pub fn g() {}\n")
    crate = import_cycles.RustCrate("t", src / "lib.rs")
    edges = {k: v for k, v in crate.edges().items()}
    assert edges[("a",)] == {("m", "inner")}  # super:: in the inline module stays in a
    assert edges[("m",)] == {("m", "inner")}  # the glob re-export (and a bare child path)
    assert edges[("m", "inner")] == {("g",)}  # a macro called by its path
    assert edges[("h",)] == {("m", "inner")}  # the glob re-export followed to the definer
    assert edges[("k",)] == {("m",)}
    assert edges[("b",)] == {("b", "c")}
    (src / "g.rs").write_text("macro_rules! mac { () => {} }\npub(crate) use mac;\nfn u() { crate::h::h() }\n")
    crate = import_cycles.RustCrate("t", src / "lib.rs")
    assert import_cycles.circles(crate.edges()) == [[("g",), ("h",), ("m", "inner")]]


def test_the_circle_checker_finds_a_circle(tmp_path):
    """The checker is not vacuous: two Python modules that import each other are a circle."""
    sys.path.insert(0, str(ROOT / "tools"))
    import import_cycles

    assert import_cycles.circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert import_cycles.circles({"a": {"b"}, "b": set()}) == []
    trees = import_cycles.RustCrate.expand("super::{slave::{self, Kind as K}, description::VarType}")
    assert trees == [(["super", "slave"], "slave"), (["super", "slave", "Kind"], "K"),
                     (["super", "description", "VarType"], "VarType")]


def source_files():
    for pattern in ("src/**/*.rs", "fmu-build/src/**/*.rs", "waverider-py/src/**/*.rs", "python/waverider/**/*.py",
                    "build*.rs"):
        yield from ROOT.glob(pattern)


def test_no_source_file_over_800_lines():
    long = {str(f.relative_to(ROOT)): n for f in source_files() if (n := len(f.read_text().splitlines())) > MAX_LINES}
    assert not long, f"over {MAX_LINES} lines: {long}"


def test_what_a_user_sees_is_unchanged():
    """The fingerprints of tools/snapshot.py equal tests/data/snapshot.json (recorded before the
    layout moves of issue 23; recorded anew only by a change meant to change what a user sees)."""
    golden = ROOT / "tests/data/snapshot.json"
    out = subprocess.run([sys.executable, str(ROOT / "tools/snapshot.py"), "check", str(golden)],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout + out.stderr


def test_readme_is_short_and_its_links_and_code_hold():
    """The README is the entry page (at most 250 lines): every relative link in it names a file
    of the repository, and every Python block in it runs as printed from the repository root
    (the "Python" block's printed verdict is checked by test_package.py's
    test_readme_example_runs; here the fmpy loop must fly its 30 s and libcosim its SSP)."""
    import os
    import re
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    for target in re.findall(r"\]\(([^)#\s]+)\)", text):
        if not target.startswith("http"):
            assert (ROOT / target).exists(), target
    from docblocks import block
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        fmpy_scope: dict = {}
        exec(compile(block("README.md", "readme-fmpy"), "README.md fmpy", "exec"), fmpy_scope)
        assert fmpy_scope["k"] == 5999  # every step taken (a Discard raises)
        cosim_scope: dict = {}
        exec(compile(block("README.md", "readme-libcosim"), "README.md libcosim", "exec"), cosim_scope)
        assert cosim_scope["ok"] is True
    finally:
        os.chdir(cwd)


