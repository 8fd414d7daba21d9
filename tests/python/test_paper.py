"""`waverider paper --out DIR` writes the report with Tables 1-5 and the Figs. 5-9 PNGs (issue 2).

Every number of the report's tables is checked, on both sides of each "model / paper" cell:
* the paper's side against tests/data/paper-tables.json (the transcription the binary embeds; a
  copy of the spec's paper/tables.json). The report prints those values with Rust's `{}`, the
  shortest decimal that round-trips, so they must parse back to the JSON's doubles exactly;
* the model's side against MODEL.md (version 3) §13, copied verbatim to
  tests/data/model-section13.md. Both documents print rounded numbers, so two prints a and b of
  one value satisfy |a - b| < ½ unit of a's last digit + ½ unit of b's last digit (compared as
  decimals, exactly; two prints with the same number of digits must be equal).
Trim residuals must meet MODEL.md (S-10.1), <= 1e-10; Riccati residuals the README's 1e-9. The
`--json` summary must agree with the report's h = 5 ms Gauss-Seidel cells. The five figures must
be the PNGs the report links, each of the shape of its panel count, not blank, with as many drawn
runs as the paper's figure, and all different (Pillow comes with matplotlib).
"""
import hashlib
import json
import re
import subprocess
import sys
from decimal import Decimal

import pytest
from PIL import Image

from conftest import ROOT

DATA = ROOT / "tests" / "data"
NUM = r"[+\-−]?\d+(?:\.\d*)?(?:[eE][+\-−]?\d+)?"
# The five figures and their panel count (examples/plot_figures.py: one panel per variable).
FIGURES = {"fig5_rigid_states.png": 5, "fig6_rigid_inputs.png": 2, "fig7_flexible_rigid_states.png": 5,
           "fig8_flexible_modal_states.png": 6, "fig9_flexible_inputs.png": 2}
# Runs drawn in each figure: the rigid loop in Figs. 5-6; the flexible plant under the rigid and
# under the flexible LQR in Figs. 7-9 (matplotlib's first two line colours, C0 and C1).
RUNS = {"fig5_rigid_states.png": 1, "fig6_rigid_inputs.png": 1, "fig7_flexible_rigid_states.png": 2,
        "fig8_flexible_modal_states.png": 2, "fig9_flexible_inputs.png": 2}
LINE_COLOURS = [(31, 119, 180), (255, 127, 14)]


# ---- Markdown -----------------------------------------------------------------------------------

def sections(md):
    """[(heading text, body)] for every ATX heading (# to ######) of a Markdown document."""
    out, name, body = [], None, []
    for line in md.splitlines():
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            if name is not None:
                out.append((name, "\n".join(body)))
            name, body = m.group(1), []
        else:
            body.append(line)
    if name is not None:
        out.append((name, "\n".join(body)))
    return out


def section(md, prefix):
    """The body of the one section whose heading starts with prefix."""
    found = [body for head, body in sections(md) if head.startswith(prefix)]
    assert len(found) == 1, (prefix, [head for head, _ in sections(md)])
    return found[0]


def table(body):
    """The first pipe table of a section: (header cells, rows of cells), separator row checked."""
    lines = body.splitlines()
    start = next(i for i, line in enumerate(lines) if line.lstrip().startswith("|"))
    block = []
    for line in lines[start:]:
        if not line.lstrip().startswith("|"):
            break
        block.append(line)

    def cells(line):
        line = line.strip()
        assert line.startswith("|") and line.endswith("|"), line
        return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line[1:-1])]

    header, sep, rows = cells(block[0]), cells(block[1]), [cells(b) for b in block[2:]]
    assert all(re.fullmatch(r":?-{3,}:?", s) for s in sep), block[1]
    assert all(len(r) == len(header) for r in rows), block
    return header, rows


# ---- numbers ------------------------------------------------------------------------------------

def dec(s):
    s = s.strip().replace("−", "-")
    assert re.fullmatch(NUM, s), s
    return Decimal(s)


def same_value(model_print, spec_print):
    """Two rounded prints of one number (see the module doc)."""
    a, b = dec(model_print), dec(spec_print)
    half = Decimal(5).scaleb(a.as_tuple().exponent - 1) + Decimal(5).scaleb(b.as_tuple().exponent - 1)
    return abs(a - b) < half


def assert_model(report, spec, what):
    assert same_value(report, spec), f"{what}: report {report}, MODEL.md §13 {spec}"


def assert_paper(printed, value, what):
    assert float(printed.replace("−", "-")) == value, f"{what}: report {printed}, paper-tables.json {value}"


def nums(s):
    return re.findall(NUM, s)


def split_cell(cell):
    """'model / paper' -> (model, paper)."""
    model, paper = cell.split(" / ")
    return model.strip(), paper.strip()


def model_modes(text, spec):
    """[(mode, re, im or None)] of a model eigenvalue list: the report writes 'phugoid 0.0002 ±
    0.0377i', MODEL.md '+0.0002 ± 0.0377i (phugoid)'."""
    pat = (rf"\s*(?P<re>{NUM})(?: ± (?P<im>{NUM})i)? \((?P<name>[^)]+)\)\s*" if spec
           else rf"\s*(?P<name>.+?) (?P<re>{NUM})(?: ± (?P<im>{NUM})i)?\s*")
    out = []
    for part in text.split(";"):
        m = re.fullmatch(pat, part)
        assert m, (part, text)
        out.append((m["name"], m["re"], m["im"]))
    return out


def paper_modes(text):
    """{'phugoid': [re, im], 'short_period': [a, b], 'altitude': x, 'aeroelastic': [[re, im], ...]}
    as printed by the report."""
    out = {}
    for part in text.split(";"):
        m = re.fullmatch(rf"\s*(phugoid|short period|altitude|AE(\d)) (.*?)\s*", part)
        assert m, (part, text)
        name, ae, rest = m.groups()
        if name == "phugoid":
            re_, im = re.fullmatch(rf"({NUM}) ± ({NUM})i", rest).groups()
            out["phugoid"] = [re_, im]
        elif name == "short period":
            out["short_period"] = list(re.fullmatch(rf"({NUM}), ({NUM})", rest).groups())
        elif name == "altitude":
            out["altitude"] = re.fullmatch(NUM, rest).group(0)
        else:
            assert int(ae) == len(out.setdefault("aeroelastic", [])) + 1, text
            out["aeroelastic"].append(list(re.fullmatch(rf"({NUM}) ± ({NUM})i", rest).groups()))
    return out


def assert_paper_tree(printed, value, what):
    if isinstance(value, dict):
        assert set(printed) == set(value), (what, printed, value)
        for k in value:
            assert_paper_tree(printed[k], value[k], f"{what} {k}")
    elif isinstance(value, list):
        assert len(printed) == len(value), (what, printed, value)
        for i, (p, v) in enumerate(zip(printed, value)):
            assert_paper_tree(p, v, f"{what}[{i}]")
    else:
        assert_paper(printed, value, what)


# ---- the test -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def tables():
    return json.loads((DATA / "paper-tables.json").read_text())


@pytest.fixture(scope="module")
def spec():
    return (DATA / "model-section13.md").read_text()


def test_report_sections(paper):
    _, report, _ = paper
    for heading in ["Table 1", "Table 2", "Tables 3-5", "LQR gains", "Linear closed loop", "Sampled-data closed loop",
                    "Figures 5-9", "Where and why the model differs"]:
        section(report, heading)
    assert "does not state the size of its CG shift" in report


def test_trim_tables(paper, tables, spec):
    _, report, _ = paper
    _, spec_rows = table(section(spec, "Tables 1–2"))
    _, t1 = table(section(report, "Table 1"))
    _, t2 = table(section(report, "Table 2"))
    p1, p2 = tables["table1_rigid_trim"], tables["table2_flexible_trim"]
    assert len(t1) == len(p1) == len(spec_rows) == len(t2) == len(p2) == 5
    for r1, r2, q1, q2, s in zip(t1, t2, p1, p2, spec_rows):
        case = r1[0]
        ma, h_km = nums(case)
        assert case == r2[0] == s[0], (case, r2[0], s[0])
        assert float(ma) == q1["mach"] == q2["mach"] and float(h_km) * 1000 == q1["h"] == q2["h"], case
        # Table 1: v, alpha, phi, delta_e (model / paper), residual.
        for col, key, spec_col in [(1, "v", 1), (2, "alpha", 2), (3, "phi", 3), (4, "delta_e", 4)]:
            model, printed = split_cell(r1[col])
            assert_paper(printed, q1[key], f"Table 1 {case} {key}")
            assert_model(model, split_cell(s[spec_col])[0], f"Table 1 {case} {key}")
            assert_paper(split_cell(s[spec_col])[1], q1[key], f"MODEL.md §13 Table 1 {case} {key}")
        assert float(r1[5]) <= 1e-10, (case, r1[5])  # MODEL.md (S-10.1): max |r_s| <= 1e-10
        # Table 2: alpha, phi, delta_e (model / paper), eta (model), eta (paper), residual.
        for col, key, spec_col in [(1, "alpha", 5), (2, "phi", 6), (3, "delta_e", 7)]:
            model, printed = split_cell(r2[col])
            assert_paper(printed, q2[key], f"Table 2 {case} {key}")
            assert_model(model, split_cell(s[spec_col])[0], f"Table 2 {case} {key}")
            assert_paper(split_cell(s[spec_col])[1], q2[key], f"MODEL.md §13 Table 2 {case} {key}")
        model_eta, spec_eta = nums(r2[4]), nums(s[8])
        assert len(model_eta) == len(spec_eta) == 3, (r2[4], s[8])
        for i, (a, b) in enumerate(zip(model_eta, spec_eta)):
            assert_model(a, b, f"Table 2 {case} eta{i + 1}")
        assert_paper_tree(nums(r2[5]), q2["eta"], f"Table 2 {case} eta (paper)")
        assert float(r2[6]) <= 1e-10, (case, r2[6])


def test_eigenvalue_tables(paper, tables, spec):
    _, report, _ = paper
    header, rows = table(section(report, "Tables 3-5"))
    assert header == ["case", "model", "paper"]
    _, spec_rows = table(section(spec, "Table 3 style"))
    key = lambda label: ("cg_forward" if "forward" in label else "cg_aft" if "aft" in label else "nominal",
                         label.rsplit(",", 1)[1].strip())
    spec_by_case = {key(r[0]): r[1] for r in spec_rows}
    ev = tables["eigenvalues_mach8_26km"]
    expected = [(c, k) for c in ("nominal", "cg_forward", "cg_aft") for k in ("rigid", "flexible")]
    assert [key(r[0]) for r in rows] == expected and sorted(spec_by_case) == sorted(expected)
    for label, model, printed in rows:
        case, kind = key(label)
        got, want = model_modes(model, spec=False), model_modes(spec_by_case[(case, kind)], spec=True)
        assert [m[0] for m in got] == [m[0] for m in want], (label, got, want)
        for (name, re_a, im_a), (_, re_b, im_b) in zip(got, want):
            assert_model(re_a, re_b, f"{label} {name} Re")
            assert (im_a is None) == (im_b is None), (label, name)
            if im_a is not None:
                assert_model(im_a, im_b, f"{label} {name} Im")
        assert_paper_tree(paper_modes(printed), ev[case][kind], f"{label} (paper)")


def test_lqr_tables(paper, tables, spec):
    _, report, _ = paper
    body = section(report, "LQR gains")
    header, rows = table(body)
    assert header == ["gain", "row", "v", "alpha", "q", "h", "theta"]
    rigid = {}
    for m in re.finditer(r"^\* rigid K, row (φ|δ_e): \[(.*?)\]; seed \[(.*?)\]$", spec, re.M):
        rigid[m[1].replace("δ_e", "δe")] = m[2].split(", ")
    flexible = {m[1].replace("δ_e", "δe"): m[2].split(", ")
                for m in re.finditer(r"^\* flexible K \(11 states\), row (φ|δ_e): \[(.*?)\]$", spec, re.M)}
    assert sorted(rigid) == sorted(flexible) == ["δe", "φ"]
    paper_k = tables["lqr_rigid_mach8_26km"]["K"]
    assert [(r[0], r[1]) for r in rows] == [("rigid K (model)", "φ"), ("rigid K (paper)", "φ"),
                                           ("rigid K (model)", "δe"), ("rigid K (paper)", "δe")]
    for gain, row, *vals in rows:
        i = ["φ", "δe"].index(row)
        if gain == "rigid K (model)":
            assert len(vals) == len(rigid[row]) == 5
            for j, (a, b) in enumerate(zip(vals, rigid[row])):
                assert_model(a, b, f"rigid K[{row}, {header[2 + j]}]")
        else:
            assert_paper_tree(vals, paper_k[i], f"paper K[{row}]")
    # The flexible gain: the second table of the section.
    header, rows = table(body.split("Flexible (11-state) K", 1)[1])
    assert header[1:] == ["v", "alpha", "q", "h", "theta", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"]
    assert [r[0] for r in rows] == ["φ", "δe"]
    for row, *vals in rows:
        assert len(vals) == len(flexible[row]) == 11
        for j, (a, b) in enumerate(zip(vals, flexible[row])):
            assert_model(a, b, f"flexible K[{row}, {header[1 + j]}]")
    rel = re.search(rf"Relative Riccati residuals: rigid ({NUM}), flexible ({NUM})\.", body)
    assert rel and all(float(x) <= 1e-9 for x in rel.groups()), rel  # README "CARE": required 1e-9


def test_linear_closed_loop_table(paper, spec):
    _, report, _ = paper
    _, rows = table(section(report, "Linear closed loop"))
    _, spec_rows = table(section(spec, "Closed loop, linear"))
    assert [r[0].replace("paper's", "seed's") for r in rows] == [s[0] for s in spec_rows] and len(rows) == 5
    for (label, a), (_, b) in zip(rows, spec_rows):
        assert_model(a, b, f"linear closed loop, {label}")


def parse_verdict(cell, spec):
    """(verdict, {number name: print}) of a sampled-data closed-loop cell."""
    m = re.fullmatch(rf"(converged|bounded) \(e\(30\) = ({NUM})\)", cell)
    if m:
        return m[1], {"e(30)": m[2]}
    m = re.fullmatch(rf"diverged in the hold interval from t = ({NUM}) s: elevator windward shock detaches (.*)", cell)
    assert m, cell
    detail = (rf"\(M∞ (?P<M>{NUM}), δ (?P<delta>{NUM}) rad\)" if spec
              else rf"\(MODEL\.md S-3\.3\): M = (?P<M>{NUM}), deflection (?P<delta>{NUM}) rad > maximum {NUM} rad")
    d = re.fullmatch(detail, m[2])
    assert d, cell
    return "diverged", {"t": m[1], "M": d["M"], "delta": d["delta"]}


def test_sampled_data_table_and_json(paper, spec):
    _, report, summary = paper
    header, rows = table(section(report, "Sampled-data closed loop"))
    assert header == ["case", "h [s]", "Gauss-Seidel", "Jacobi"]
    _, spec_rows = table(section(spec, "Sampled-data closed loop"))
    assert len(rows) == len(spec_rows) == 9
    cells = {}
    for r, s in zip(rows, spec_rows):
        assert r[0].replace("LQR", "K") == s[0] and r[1] == s[1], (r, s)
        for col, ordering in [(2, "gauss_seidel"), (3, "jacobi")]:
            (v, got), (w, want) = parse_verdict(r[col], spec=False), parse_verdict(s[col], spec=True)
            assert v == w and sorted(got) == sorted(want), (r[col], s[col])
            for name in got:
                assert_model(got[name], want[name], f"{r[0]}, h = {r[1]}, {ordering}: {name}")
            cells[(r[0], r[1], ordering)] = (v, got)
    # --json: the h = 5 ms Gauss-Seidel loops that the figures draw, as in the table.
    assert summary["figures"] is True
    for tag, label in [("rigid_rigid", "rigid plant + rigid LQR"), ("flexible_rigid", "flexible plant + rigid LQR"),
                       ("flexible_flexible", "flexible plant + flexible LQR")]:
        v, got = cells[(label, "0.005", "gauss_seidel")]
        loop = summary["loops"][tag]
        assert loop["verdict"] == v, (tag, loop)
        if v == "diverged":
            # At the communication point: an exact multiple of h (64 × 5 ms), printed 0.320.
            assert loop["diverged_at"] == pytest.approx(0.320, abs=1e-12) and got["t"] == "0.320", loop
            assert "elevator windward shock detaches" in loop["reason"]
        else:
            assert loop["diverged_at"] is None
            assert f"{loop['e_final']:.4f}" == got["e(30)"], (tag, loop)


def test_figures(paper):
    out_dir, report, _ = paper
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", section(report, "Figures 5-9"))
    assert linked == list(FIGURES)
    assert sorted(p.name for p in out_dir.glob("fig*.png")) == sorted(FIGURES)
    digests = set()
    for name, panels in FIGURES.items():
        path = out_dir / name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert 20_000 < path.stat().st_size < 2_000_000, (name, path.stat().st_size)
        with Image.open(path) as im:
            im.verify()
        with Image.open(path) as im:
            assert im.format == "PNG"
            width, height = im.size
            rgb = im.convert("RGB")
            # plot_figures.py: figsize (7, 1.7 n + 0.6) inches for n panels; the aspect checks n.
            assert 500 <= width <= 2000, (name, im.size)
            assert height / width == pytest.approx((1.7 * panels + 0.6) / 7, rel=0.02), (name, im.size)
            colours = rgb.getcolors(maxcolors=1 << 20)
            assert colours is not None and len(colours) > 100, name  # not blank
            counts = {c: n for n, c in colours}
            drawn = [c for c in LINE_COLOURS if counts.get(c, 0) > 20]
            assert len(drawn) == RUNS[name], (name, {c: counts.get(c, 0) for c in LINE_COLOURS})
            digests.add(hashlib.sha256(rgb.tobytes()).hexdigest())
    assert len(digests) == len(FIGURES)  # five different images


def test_plot_script_needs_no_package(paper):
    """`waverider paper` runs the plot script it embeds with any interpreter that has numpy and
    matplotlib: the script must not import the waverider package (it used to be the thin
    examples/plot_figures.py wrapper, which needs it)."""
    out_dir, _, _ = paper
    script = (out_dir / "plot_figures.py").read_text()
    assert "def main(out: str) -> None:" in script
    assert "import waverider" not in script and "from waverider" not in script


def test_tracking_section(paper, waverider):
    """The tracking section (issue 11): one row per scenario that `waverider scenario --json` lists,
    each row's figures those of the `simulate` command it prints (flown here through the CLI), the
    CSVs and both tracking figures written."""
    out_dir, report, summary = paper
    body = section(report, "Tracking (issue 11)")
    header, rows = table(body)
    assert header[:3] == ["scenario", "controller", "verdict"]
    listed = waverider("scenario")["tracking"]
    assert [r[0] for r in rows] == [t["name"] for t in listed]
    for row, t in zip(rows, listed):
        assert row[1] == t["controller"]
        cmd = t["simulate"]
        assert cmd.startswith(f"waverider simulate --mach {t['mach']:g} --altitude {t['altitude']:g} --controller "
                              f"{t['controller']} --command {t['command']} --duration {t['duration']:g} ")
        assert f"    {cmd}\n" in body, cmd
        assert (out_dir / f"tracking_{t['name']}.csv").stat().st_size > 0
    # Row a_velocity against the CLI run of its command.
    t = listed[0]
    cli = waverider("simulate", "--mach", str(t["mach"]), "--altitude", str(t["altitude"]), "--controller",
                    t["controller"], "--command", t["command"], "--duration", str(t["duration"]))
    row = rows[0]
    assert row[2] == cli["verdict"] == summary["tracking"][t["name"]]["verdict"] == "converged"
    settling_v, settling_h = (c.strip() for c in row[5].split("/"))
    assert abs(float(settling_v) - cli["tracking"]["settling_time_v"]) <= 5e-4 and settling_h == "–"
    assert abs(float(row[3]) - cli["tracking"]["v_error"]) <= 0.005 * cli["tracking"]["v_error"]
    for fig in ["tracking_a.png", "tracking_b.png"]:
        assert (out_dir / fig).stat().st_size > 10000, fig
        assert f"]({fig})" in report


def test_model_chapter_tables_are_the_report(paper):
    """The book's model chapter (docs/model.md) shows the report's tables as this binary writes
    them (tools/paper_sections.py copies them; issue 25: no hand-copied figure)."""
    out_dir, _, _ = paper
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "paper_sections.py"), "check", "--report",
                        str(out_dir / "report.md")], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    changed = out_dir / "report-changed.md"
    changed.write_text((out_dir / "report.md").read_text().replace("0.0217 / 0.02", "0.0218 / 0.02"))
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "paper_sections.py"), "check", "--report", str(changed)],
                       capture_output=True, text=True)
    assert r.returncode == 1, "the check does not see a changed figure"


def test_robustness_section(paper, waverider):
    """`waverider paper`'s robustness section (issue 26; the report of the module fixture): the
    rigid LQR on the flexible plant is reported unstable, the other rows carry the numbers of
    `waverider margins`."""
    md = paper[1]
    body = md.split("## Robustness (issue 26)", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in body.splitlines() if line.startswith("| ") and "LQR" in line]
    assert len(rows) == 6, rows
    assert all("unstable" in row for row in rows if "rigid LQR on the flexible plant" in row)
    for row, (design, kind) in zip([rows[0], rows[1], rows[4], rows[5]],
                                   [("rigid", "continuous"), ("rigid", "sampled"), ("flexible", "continuous"),
                                    ("flexible", "sampled")]):
        m = waverider("margins", "--design", design)[kind]
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert float(cells[4]) == round(m["disk"]["alpha_max"], 4), (row, m["disk"])
        assert float(cells[5]) == round(m["delay_margin_both_s"], 4), row
        assert re.search(rf"{m['loops'][1]['delay_margin_s']:.4f} s", cells[3]), row
