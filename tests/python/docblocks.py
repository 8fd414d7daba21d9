"""The fenced code blocks of the README and the book, as tests read them (issue 25).

A fence opens with three or more backticks or tildes, indented by any number of spaces (a block
inside a list item is indented like the item's text), and closes with a line of the same
character, at least as long, and nothing else; the body is dedented by the opening fence's
indentation. The marker of a block is an HTML comment on the last non-blank line before its
fence (docs/tooling.md):

* ``<!-- not-run: REASON -->``
* ``<!-- output-of: COMMAND -->`` (or ``previous``)
* ``<!-- run-by: tests/FILE block=ID -->``: the test FILE reads this block with
  ``block(PAGE, ID)`` (Python) or by the same rule (Rust: tests/tracking.rs) and runs it.

``block(page, id)`` is how a test that runs a block finds it: by its marker id, never by its
position on the page.
"""
import pathlib
import re
from typing import NamedTuple

ROOT = pathlib.Path(__file__).resolve().parents[2]
OPEN = re.compile(r"^( *)(`{3,}|~{3,})\s*([^`\s]*)[^`]*$")
MARKER = re.compile(r"<!--\s*(not-run|run-by|output-of):\s*(.*?)\s*-->\s*$")
BLOCK_ID = re.compile(r"^(\S+)\s+block=([A-Za-z0-9_-]+)$")


class Block(NamedTuple):
    line: int          # 1-based line of the opening fence
    lang: str
    body: str
    kind: "str | None"  # not-run, run-by, output-of or None
    value: "str | None"
    end: int           # 1-based line of the closing fence


def blocks_of(text: str) -> "list[Block]":
    """Every fenced block of the Markdown `text`, in order. An unclosed fence runs to the end."""
    lines = text.split("\n")
    out, i = [], 0
    while i < len(lines):
        m = OPEN.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang = len(m.group(1)), m.group(2), m.group(3)
        before = next((lines[k].strip() for k in range(i - 1, -1, -1) if lines[k].strip()), "")
        mk = MARKER.search(before)
        j = i + 1
        close = re.compile(rf"^ *{re.escape(fence[0])}{{{len(fence)},}}\s*$")
        while j < len(lines) and not close.match(lines[j]):
            j += 1
        body = "".join(line[min(indent, len(line) - len(line.lstrip(" "))):] + "\n" for line in lines[i + 1:j])
        out.append(Block(i + 1, lang, body, mk.group(1) if mk else None, mk.group(2) if mk else None, j + 1))
        i = j + 1
    return out


def blocks(page: pathlib.Path) -> "list[Block]":
    return blocks_of(page.read_text())


def without_blocks(text: str) -> str:
    """`text` with every fenced block blanked (line numbers kept): links inside code are not links."""
    lines = text.split("\n")
    for b in blocks_of(text):
        for k in range(b.line - 1, min(b.end, len(lines))):
            lines[k] = ""
    return "\n".join(lines)


def run_by(value: str) -> "tuple[str, str | None]":
    """(test file, block id) of a run-by marker's value; the id is None when it has none."""
    m = BLOCK_ID.match(value)
    return (m.group(1), m.group(2)) if m else (value, None)


def block(page: str, block_id: str) -> str:
    """The body of the block of `page` (relative to the repository root) marked `block=block_id`."""
    hits = [b for b in blocks(ROOT / page) if b.kind == "run-by" and run_by(b.value or "")[1] == block_id]
    assert len(hits) == 1, f"{page}: {len(hits)} blocks marked block={block_id}"
    return hits[0].body
