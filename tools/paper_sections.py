"""The model chapter's numbers (issue 25), copied from `waverider paper`'s report, never typed.

    python tools/paper_sections.py write [--report out/paper/report.md] [--page docs/model.md]
    python tools/paper_sections.py check [--report FILE] [--page docs/model.md]

`write` puts the report's tables (the sections named in SECTIONS, each heading one level
deeper) into the page between `<!-- paper-report:begin -->` and `<!-- paper-report:end -->`;
`check` fails when they differ from the report (tests/python/test_paper.py checks the page
against the report it generates). Without --report, `write` runs `waverider paper` into a
temporary directory first (about 15 s: it also plots the figures).
"""
import argparse
import os
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "model.md"
BEGIN, END = "<!-- paper-report:begin -->", "<!-- paper-report:end -->"
#: The report's sections the chapter shows, by the start of their heading.
SECTIONS = ["Table 1", "Table 2", "Tables 3-5", "LQR gains", "Sampled-data closed loop"]


def extract(report: str) -> str:
    """The SECTIONS of `report` (with their subsections), headings one level deeper."""
    parts = re.split(r"(?m)^(?=## )", report)
    keep = [p for p in parts if any(p.startswith("## " + s) for s in SECTIONS)]
    if len(keep) != len(SECTIONS):
        raise SystemExit(f"the report lacks a section of {SECTIONS}")
    text = "".join(keep).rstrip("\n") + "\n"
    return re.sub(r"(?m)^(#+) ", lambda m: "#" + m.group(1) + " ", text)


def split(page: pathlib.Path) -> "tuple[str, str, str]":
    text = page.read_text()
    head, rest = text.split(BEGIN + "\n", 1)
    body, tail = rest.split(END, 1)
    return head, body, tail


def report_text(path: "pathlib.Path | None") -> str:
    if path is not None:
        return path.read_text()
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, WAVERIDER_PYTHON=os.environ.get("WAVERIDER_PYTHON", sys.executable))
        subprocess.run([str(ROOT / "target" / "release" / "waverider"), "paper", "--out", d], check=True, env=env,
                       stdout=subprocess.DEVNULL)
        return (pathlib.Path(d) / "report.md").read_text()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cmd", choices=["write", "check"])
    ap.add_argument("--report", type=pathlib.Path)
    ap.add_argument("--page", type=pathlib.Path, default=PAGE)
    a = ap.parse_args()
    want = extract(report_text(a.report))
    head, body, tail = split(a.page)
    if a.cmd == "write":
        a.page.write_text(head + BEGIN + "\n" + want + END + tail)
        print(f"wrote the report's tables into {a.page}")
        return 0
    if body != want:
        print(f"{a.page}: the tables differ from the report; run `python tools/paper_sections.py write`")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
