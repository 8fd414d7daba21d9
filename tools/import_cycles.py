#!/usr/bin/env python3
"""Import circles among the project's own modules (issue 23: "no two modules import each other,
directly or through others").

A module is a source file: a Rust file of one of the workspace's crates (the library, each binary,
fmu-build, the Python extension), or a Python module of the package `waverider`. An edge A -> B
means that A names B:

- Rust: every path that starts with `crate::`, `super::` or `self::` (in `use` declarations and in
  expressions alike), and in a binary every `waverider::...` path into the library (which cannot
  close a circle, since the library never names a binary). A path is resolved to the longest
  prefix that is a file module; a name that the module re-exports with `pub use` is followed to
  the module that defines it, so a `mod.rs` that re-exports its children does not join them into
  one circle. `mod x;` declarations are not imports. Test modules (`#[cfg(test)] mod tests`) are
  left out: a test may name what it tests.
- Python: `import waverider.x`, `from waverider.x import y`, `from . import x`, `from .x import y`,
  at any depth (an import inside a function is still an import).

A circle is a strongly connected component of more than one module. The script prints each and
exits 1 if there is any, 0 if there is none.

    python3 tools/import_cycles.py [--graph]     # --graph: print every edge too
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# (crate name as other crates spell it, crate root file, library crate it may name or None)
RUST_CRATES = [
    ("waverider", ROOT / "src/lib.rs"),
    ("bin:waverider", ROOT / "src/bin/waverider/main.rs"),
    ("fmu-build", ROOT / "fmu-build/src/main.rs"),
    ("waverider-py", ROOT / "waverider-py/src/lib.rs"),
]
PYTHON_PACKAGE = ROOT / "python/waverider"

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def strip_comments(text: str) -> str:
    """Rust source without comments and string literals (kept as empty strings)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
        elif c == "r" and re.match(r'r#*"', text[i:]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = re.match(r"r(#*)\"", text[i:]).group(1)
            end = text.find('"' + hashes, i + 2 + len(hashes))
            out.append('""')
            i = n if end < 0 else end + 1 + len(hashes)
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append('""')
            i = j + 1
        elif c == "'" and re.match(r"'(\\.|[^\\'])'", text[i:]):
            m = re.match(r"'(\\.|[^\\'])'", text[i:])
            out.append("' '")
            i += m.end()
        else:
            out.append(c)
            i += 1
    return "".join(out)


def without_tests(code: str) -> str:
    """The code without `#[cfg(test)]` items (a `mod tests { ... }` block or a single item)."""
    while True:
        m = re.search(r"#\[cfg\(test\)\]", code)
        if not m:
            return code
        brace = code.find("{", m.end())
        semi = code.find(";", m.end())
        if semi >= 0 and (brace < 0 or semi < brace):
            code = code[: m.start()] + code[semi + 1 :]
            continue
        depth, j = 0, brace
        while j < len(code):
            if code[j] == "{":
                depth += 1
            elif code[j] == "}":
                depth -= 1
                if depth == 0:
                    break
            j += 1
        code = code[: m.start()] + code[j + 1 :]


class RustCrate:
    """The file modules of one crate and what each names."""

    def __init__(self, name: str, root: Path):
        self.name = name
        self.files: dict[tuple[str, ...], Path] = {}
        self.code: dict[tuple[str, ...], str] = {}
        self._collect((), root, root.parent, is_root=True)
        self.reexports = {m: self._reexports(m) for m in self.code}

    def _collect(self, path: tuple[str, ...], file: Path, directory: Path, is_root: bool = False) -> None:
        self.files[path] = file
        text = file.read_text()
        # A file the build generates and includes (`include!(concat!(env!("OUT_DIR"), "/x.rs"))`)
        # is part of the module: its paths are the module's edges (the newest build's copy).
        for m in re.finditer(r'include!\(concat!\(env!\("OUT_DIR"\),\s*"/([^"]+)"\)\)', text):
            built = sorted(ROOT.glob(f"target/*/build/*/out/{m.group(1)}"), key=lambda f: f.stat().st_mtime)
            if not built:
                raise SystemExit(f"{file}: includes OUT_DIR/{m.group(1)}, which no build has written: build first")
            text += "\n" + built[-1].read_text()
        code = without_tests(strip_comments(text))
        self.code[path] = code
        # A root or mod.rs owns its directory; x.rs owns x/.
        sub = directory if (is_root or file.name == "mod.rs") else directory / file.stem
        for m in re.finditer(rf"(?m)^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+({IDENT})\s*;", code):
            child = m.group(1)
            attr = re.search(rf'#\[path\s*=\s*""\]\s*(?:pub\s+)?mod\s+{child}\b', code)
            assert attr is None, f"#[path] modules are not handled ({file})"
            for cand in (sub / f"{child}.rs", sub / child / "mod.rs"):
                if cand.exists():
                    self._collect(path + (child,), cand, cand.parent)
                    break

    def _use_trees(self, code: str, public_only: bool) -> list[str]:
        pat = r"(?:^|[;{}\s])pub(?:\([^)]*\))?\s+use\s+([^;]+);" if public_only else r"(?:^|[;{}\s])use\s+([^;]+);"
        return [m.group(1) for m in re.finditer(pat, code)]

    @staticmethod
    def expand(tree: str) -> list[tuple[list[str], str]]:
        """`a::{b, c::{d as e}}` -> [(['a','b'], 'b'), (['a','c','d'], 'e')] (path, local name)."""
        tree = re.sub(r"\s+", "", tree)
        out: list[tuple[list[str], str]] = []

        def walk(prefix: list[str], s: str) -> None:
            if "{" not in s:
                alias = None
                if "as" in s and re.search(r"(?<=[A-Za-z0-9_])as(?=[A-Za-z_])", s):
                    s, alias = re.split(r"(?<=[A-Za-z0-9_])as(?=[A-Za-z_])", s, maxsplit=1)
                parts = [p for p in s.split("::") if p]
                full = prefix + parts
                if full and full[-1] == "self":
                    full = full[:-1]
                if full:
                    out.append((full, alias or (full[-1] if full[-1] != "*" else "*")))
                return
            head, rest = s.split("{", 1)
            inner = rest[: rest.rfind("}")]
            base = prefix + [p for p in head.split("::") if p]
            depth, start = 0, 0
            for i, ch in enumerate(inner + ","):
                if ch == "{":
                    depth += 1
                elif ch == "}":
                    depth -= 1
                elif ch == "," and depth == 0:
                    part = inner[start:i]
                    if part:
                        walk(base, part)
                    start = i + 1

        walk([], tree)
        return out

    def absolute(self, module: tuple[str, ...], segs: list[str], inline: int = 0) -> list[str] | None:
        """The path from the crate root, or None for another crate's path. `inline` is the number
        of inline modules (`mod x { ... }`) around the path inside its file: its first `inline`
        `super`s stay in the file, the module the edges are counted for."""
        if segs[0] == "crate":
            return segs[1:]
        if segs[0] in ("super", "self"):
            base = list(module)
            i = 0
            while i < len(segs) and segs[i] in ("super", "self"):
                if segs[i] == "super":
                    if inline:
                        inline -= 1
                    else:
                        base = base[:-1]
                i += 1
            return base + segs[i:]
        # A path relative to the module (a child module's name, 2018 edition).
        if tuple(module) + (segs[0],) in self.files:
            return list(module) + segs
        return None

    def _reexports(self, module: tuple[str, ...]) -> dict[str, list]:
        """Name -> the path it re-exports (`pub use a::b as name`); key "*" holds the modules
        re-exported whole (`pub use a::*`)."""
        out: dict[str, list] = {"*": []}
        for tree in self._use_trees(self.code[module], public_only=True):
            for segs, name in self.expand(tree):
                if segs[-1] == "*":
                    absolute = self.absolute(module, segs[:-1])
                    if absolute is not None:
                        out["*"].append(absolute)
                    continue
                absolute = self.absolute(module, segs)
                if absolute is not None:
                    out[name] = absolute
        return out

    def defines(self, module: tuple[str, ...], name: str) -> bool:
        """Whether the module's own code defines the item `name` (not through a `use`)."""
        item = r"(?:fn|struct|enum|union|trait|type|const|static|mod)\s+" + re.escape(name) + r"\b"
        return re.search(item, self.code[module]) is not None or f"macro_rules! {name}" in self.code[module]

    def _offers(self, path: list[str], name: str) -> bool:
        module = tuple(path)
        if module not in self.code:
            return False
        return self.defines(module, name) or name in self.reexports.get(module, {}) or module + (name,) in self.files

    def resolve(self, absolute: list[str], depth: int = 0) -> tuple[str, ...] | None:
        """The file module a crate-absolute path lands in, following `pub use` re-exports."""
        k = len(absolute)
        while k > 0 and tuple(absolute[:k]) not in self.files:
            k -= 1
        module = tuple(absolute[:k])
        if k < len(absolute) and absolute[k] == "*":
            return module  # `use m::*`: the module itself
        if k < len(absolute) and depth < 8:
            exports = self.reexports.get(module, {})
            target = exports.get(absolute[k]) if absolute[k] != "*" else None
            if target is not None:
                followed = self.resolve(target + absolute[k + 1 :], depth + 1)
                if followed is not None:
                    return followed
            elif exports.get("*") and not self.defines(module, absolute[k]):
                # A name the module neither defines nor re-exports by name comes through a glob:
                # from the glob module that defines or re-exports it, else from the first.
                offering = [g for g in exports["*"] if self._offers(g, absolute[k])]
                if offering:
                    followed = self.resolve(offering[0] + absolute[k:], depth + 1)
                    if followed is not None:
                        return followed
        return module

    @staticmethod
    def inline_spans(code: str) -> list[tuple[int, int]]:
        """The (start, end) offsets of the inline modules' bodies (`mod x { ... }`)."""
        spans = []
        for m in re.finditer(rf"(?<![A-Za-z0-9_])mod\s+{IDENT}\s*\{{", code):
            depth, j = 0, m.end() - 1
            while j < len(code):
                if code[j] == "{":
                    depth += 1
                elif code[j] == "}":
                    depth -= 1
                    if depth == 0:
                        break
                j += 1
            spans.append((m.end(), j))
        return spans

    def edges(self) -> dict[tuple[str, ...], set[tuple[str, ...]]]:
        out: dict[tuple[str, ...], set[tuple[str, ...]]] = {m: set() for m in self.files}
        for module, code in self.code.items():
            spans = self.inline_spans(code)

            def depth_at(pos: int) -> int:
                return sum(1 for a, b in spans if a <= pos < b)

            paths: list[tuple[list[str], int]] = []
            for m in re.finditer(r"(?:^|[;{}\s])use\s+([^;]+);", code):
                paths += [(segs, depth_at(m.start(1))) for segs, _ in self.expand(m.group(1))]
            body = re.sub(r"(?:^|[;{}\s])use\s+[^;]+;", lambda u: " " * len(u.group(0)), code)
            for m in re.finditer(rf"(?<![A-Za-z0-9_:])((?:crate|super|self)(?:::{IDENT})+)", body):
                paths.append((m.group(1).split("::"), depth_at(m.start(1))))
            # A path through a child module by its bare name (`child::item`, 2018 edition).
            for m in re.finditer(rf"(?<![A-Za-z0-9_:])({IDENT}(?:::{IDENT})+)", body):
                segs = m.group(1).split("::")
                if segs[0] not in ("crate", "super", "self") and tuple(module) + (segs[0],) in self.files:
                    paths.append((segs, 0))
            for segs, inline in paths:
                absolute = self.absolute(module, segs, inline)
                if absolute is None:
                    continue
                target = self.resolve(absolute)
                if target is not None and target != module:
                    out[module].add(target)
        return out

    def label(self, module: tuple[str, ...]) -> str:
        return str(self.files[module].relative_to(ROOT))


def python_edges() -> tuple[dict[str, set[str]], dict[str, Path]]:
    files: dict[str, Path] = {}
    for f in sorted(PYTHON_PACKAGE.rglob("*.py")):
        rel = f.relative_to(PYTHON_PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        files[".".join(parts)] = f
    modules = set(files) | {"waverider._native"}

    def resolve(name: str) -> str | None:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name or None

    out: dict[str, set[str]] = {m: set() for m in files}
    for mod, f in files.items():
        package = mod if f.name == "__init__.py" else mod.rpartition(".")[0]
        for node in ast.walk(ast.parse(f.read_text())):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - (node.level - 1)]
                    stem = ".".join(base + ([node.module] if node.module else []))
                else:
                    stem = node.module or ""
                # `from pkg import sub` names the submodule only (importing a package's own
                # submodule is not an import of its __init__); `from pkg import item` names pkg.
                subs = [stem + "." + a.name for a in node.names]
                targets = subs + ([stem] if any(t not in modules for t in subs) else [])
            for t in targets:
                if not t.startswith("waverider"):
                    continue
                r = resolve(t)
                # `from pkg import sub` names sub; `from pkg import item` names pkg.
                if r is not None and r != mod:
                    out[mod].add(r)
        # `from . import x` above already resolved to x when x is a module.
    out = {m: {t for t in ts if t in files or t == "waverider._native"} for m, ts in out.items()}
    return out, files


def circles(edges: dict) -> list[list]:
    """Strongly connected components of more than one node (Tarjan, iterative)."""
    index: dict = {}
    low: dict = {}
    stack: list = []
    on: set = set()
    result: list[list] = []
    counter = 0
    for start in edges:
        if start in index:
            continue
        work = [(start, iter(sorted(edges.get(start, ()))))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on.add(start)
        while work:
            node, it = work[-1]
            advanced = False
            for nxt in it:
                if nxt not in index:
                    index[nxt] = low[nxt] = counter
                    counter += 1
                    stack.append(nxt)
                    on.add(nxt)
                    work.append((nxt, iter(sorted(edges.get(nxt, ())))))
                    advanced = True
                    break
                if nxt in on:
                    low[node] = min(low[node], index[nxt])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == node:
                        break
                if len(comp) > 1:
                    result.append(sorted(comp))
    return result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--graph", action="store_true", help="print every edge")
    args = ap.parse_args()
    found = 0
    for name, root in RUST_CRATES:
        if not root.exists():
            continue
        crate = RustCrate(name, root)
        edges = crate.edges()
        if args.graph:
            for m, ts in sorted(edges.items()):
                for t in sorted(ts):
                    print(f"{crate.label(m)} -> {crate.label(t)}")
        for comp in circles(edges):
            found += 1
            print(f"circle ({name}): " + " <-> ".join(crate.label(m) for m in comp))
    edges_py, files = python_edges()
    if args.graph:
        for m, ts in sorted(edges_py.items()):
            for t in sorted(ts):
                print(f"{m} -> {t}")
    for comp in circles(edges_py):
        found += 1
        print("circle (python): " + " <-> ".join(comp))
    if found:
        print(f"{found} import circle(s)")
        return 1
    print("no import circle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
