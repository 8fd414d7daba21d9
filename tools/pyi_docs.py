"""The docstrings of the native module's stubs, copied from the module itself (issue 25).

    python tools/pyi_docs.py          # rewrite python/waverider/_native.pyi's docstrings
    python tools/pyi_docs.py --check  # exit 1 when a stub's docstring differs from the runtime's

The Python reference (docs/api/python.md, mkdocstrings) reads `waverider._native` from its stubs,
python/waverider/_native.pyi, so a stub without a docstring is a member the reference leaves out.
The one text of each docstring is the Rust `///` comment of its #[pyfunction], #[pyclass],
#[pymethods] item or #[getter] in waverider-py/src/, which PyO3 makes the runtime `__doc__`; this
tool puts that text into the stub (replacing the one there), and tests/python/test_docs.py checks
that the two are equal, so they cannot drift. Run it after changing a docstring in Rust and
rebuilding the module (`make python-package`).

`--check` also walks the native module itself: a member of it (a function, class or constant, the
`_`-prefixed helpers the package calls included) or a public member of one of its classes (a
`Vehicle` method, a `Trim` getter) that the stub does not declare is reported, and so is a stub
item the module does not have; the stub has to be edited by hand for those (this tool only
rewrites docstrings).
"""
import ast
import inspect
import pathlib
import sys
import types
from typing import Any, Iterator, Optional

ROOT = pathlib.Path(__file__).resolve().parents[1]
STUB = ROOT / "python" / "waverider" / "_native.pyi"


def stub_items(tree: ast.Module) -> "Iterator[tuple[str, ast.AST]]":
    """(dotted name, node) of every class, function and method of the stub."""
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            yield node.name, node
            if isinstance(node, ast.ClassDef):
                for sub in node.body:
                    if isinstance(sub, ast.FunctionDef):
                        yield f"{node.name}.{sub.name}", sub


def stub_names(tree: ast.Module) -> "set[str]":
    """The dotted names the stub declares: its classes, functions and methods, and the names it
    assigns or annotates at the top level (``DEFAULTS: dict``) or in a class body."""
    names = {dotted for dotted, _ in stub_items(tree)}

    def assigned(body: "list[ast.stmt]", prefix: str) -> None:
        for node in body:
            targets = [node.target] if isinstance(node, ast.AnnAssign) else getattr(node, "targets", [])
            if isinstance(node, (ast.AnnAssign, ast.Assign)):
                names.update(prefix + t.id for t in targets if isinstance(t, ast.Name))
            if isinstance(node, ast.ClassDef) and not prefix:
                assigned(node.body, node.name + ".")
    assigned(tree.body, "")
    return names


def missing(text: str, module: Any) -> "list[str]":
    """What the stub and the module do not share: each member of the module (every name but the
    dunders and imported modules) and each public member of its classes that the stub lacks, and
    each class, function or method of the stub that the module lacks."""
    have = stub_names(ast.parse(text))
    runtime = set()
    for name, obj in vars(module).items():
        if name.startswith("__") or isinstance(obj, types.ModuleType):
            continue
        runtime.add(name)
        if isinstance(obj, type):
            runtime.update(f"{name}.{m}" for m in vars(obj) if not m.startswith("_"))
    bad = [f"{n}: in the native module, missing from the stub" for n in sorted(runtime - have)]
    # the stub's classes, functions and methods (not its type aliases, `FloatArray`)
    bad += [f"{n}: in the stub, not in the native module" for n, _ in stub_items(ast.parse(text)) if not _found(module, n)]
    return bad


def _found(module: Any, dotted: str) -> bool:
    obj = module
    for part in dotted.split("."):
        if not hasattr(obj, part):
            return False
        obj = getattr(obj, part)
    return True


def runtime_doc(module: Any, dotted: str) -> Optional[str]:
    """The cleaned runtime `__doc__` of `module.dotted` (None: none of its own, e.g. `__init__`)."""
    obj = module
    for part in dotted.split("."):
        obj = inspect.getattr_static(obj, part) if isinstance(obj, type) else getattr(obj, part)
    doc = getattr(obj, "__doc__", None)
    if dotted.endswith(("__init__", "__new__")) or not doc:
        return None
    return inspect.cleandoc(doc)


def literal(doc: str, indent: str) -> str:
    """`doc` as a docstring literal indented by `indent` (raw when it holds a backslash)."""
    assert '"""' not in doc, doc
    body = "\n".join((indent + line) if line else "" for line in doc.split("\n"))
    prefix = "r" if "\\" in doc else ""
    return f'{prefix}"""{body[len(indent):]}\n{indent}"""' if "\n" in doc else f'{prefix}"""{doc}"""'


def rewrite(text: str, module: Any) -> str:
    tree = ast.parse(text)
    lines = text.split("\n")
    edits = []  # (line, col, end_line, end_col, replacement), applied bottom up
    for dotted, node in stub_items(tree):
        doc = runtime_doc(module, dotted)
        first = node.body[0]
        has_doc = isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str)
        indent = " " * (node.col_offset + 4)
        if doc is None:
            continue
        new = literal(doc, indent)
        if has_doc:
            edits.append((first.lineno, first.col_offset, first.end_lineno, first.end_col_offset, new))
        else:
            # `def f(...) -> T: ...` or `class C: ...`: the body moves under a docstring
            same_line = first.lineno == node.lineno or lines[first.lineno - 1][:first.col_offset].rstrip().endswith(":")
            if same_line and len(node.body) == 1:
                edits.append((first.lineno, first.col_offset, first.end_lineno, first.end_col_offset, "\n" + indent + new))
            else:  # before the first statement (its decorators included)
                line = min([first.lineno] + [d.lineno for d in getattr(first, "decorator_list", [])])
                col = len(indent)
                edits.append((line, col, line, col, new + "\n" + indent))
    for line, col, end_line, end_col, new in sorted(edits, reverse=True):
        head = lines[line - 1][:col]
        tail = lines[end_line - 1][end_col:]
        if new.startswith("\n"):
            head = head.rstrip()
        lines[line - 1:end_line] = (head + new + tail).split("\n")
    return "\n".join(lines)


def mismatches(text: str, module: Any) -> "list[str]":
    """The stub items whose docstring is not the runtime's (or that have one the runtime lacks)."""
    bad = []
    for dotted, node in stub_items(ast.parse(text)):
        want = runtime_doc(module, dotted)
        got = ast.get_docstring(node, clean=True)
        if got != want:
            bad.append(f"{dotted}: the stub's docstring {'differs from' if want else 'is not'} the runtime __doc__")
    return bad


def main() -> int:
    from waverider import _native
    text = STUB.read_text()
    if "--check" in sys.argv[1:]:
        bad = missing(text, _native) + mismatches(text, _native)
        print("\n".join(bad) or f"{STUB}: every member of the module is in it, each docstring the runtime's")
        return 1 if bad else 0
    STUB.write_text(rewrite(text, _native))
    bad = mismatches(STUB.read_text(), _native)
    print(f"wrote {STUB}" + (f"; still differing: {bad}" if bad else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
