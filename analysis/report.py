"""The ``report`` sub-command: the study report page, its PDF and the study's scores CSV.

``report --study NAME --records R.json ... --figures F.png ... --out-dir DIR`` writes
``DIR/index.html`` (one page; its images are copied into ``DIR/img/``), ``DIR/report.pdf``
(matplotlib PdfPages: no LaTeX, no network) and, with ``--scores-csv``, the CSV.

Inputs are files written by the pipeline (pipelines/*.smk):
- score records (analysis score JSON plus the pipeline's ``label``, ``variant``,
  ``scan_parameter``, ``scan_value``, ``status`` and ``reason``; failed runs have status
  "failed" and no L1 values);
- figures named ``profile_<test>_<kernel>.png``, ``convergence_<test>_<kernel>.png`` and
  ``glass_energy_<kernel>_n<N>.png``;
- the glass runs' ``run_summary.json`` and ``ics glass-quality`` JSON files;
- the configuration files and the engine version stamp, for the provenance section.

Per test the page shows the profile figure at the fiducial N, the convergence figure, a table
of L1, runtime and steps per run, and a generated summary: the scheme with the lowest L1 at the
fiducial N, and the one with the lowest L1 at equal runtime read from the log-log fits
L1 = A t^s of each scheme. Scans (runs whose variant is ``Section.key=value``) get figures of L1
and runtime against the scanned value.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import re
import shutil
import subprocess
from collections import defaultdict
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from analysis.records import (BASE, REGIONS, TEST_ORDER, load_records, regions_of,
                              value_key, write_scores_csv)
from toolbox.atomic import atomic_path, write_json, write_text
from toolbox.engine import scheme_rank

QUANTITY = {"sedov": "P", "gresho": "v_phi", "evrard": "P", "sod": "P"}


# ----------------------------------------------------------------------------- fits, summaries
def loglog_fit(x: Iterable[float], y: Iterable[float]) -> tuple[float, float] | None:
    """(slope, intercept) of log10 y = slope log10 x + intercept; None if < 2 distinct x > 0."""
    xa, ya = np.asarray(list(x), float), np.asarray(list(y), float)
    ok = (xa > 0) & (ya > 0) & np.isfinite(xa) & np.isfinite(ya)
    if np.unique(xa[ok]).size < 2:
        return None
    slope, intercept = np.polyfit(np.log10(xa[ok]), np.log10(ya[ok]), 1)
    return float(slope), float(intercept)


def good(rec: dict[str, Any], region: str) -> bool:
    """True if ``rec`` succeeded and has a positive finite L1 in ``region``."""
    v = rec["l1"].get(region)
    return rec.get("status") == "ok" and v is not None and math.isfinite(v) and v > 0


def runtime_fits(records: list[dict[str, Any]], region: str) -> dict[str, tuple[float, float]]:
    """Per scheme, the fit of log L1 against log wall seconds over its successful runs."""
    by_scheme: dict[str, list[tuple[float, float]]] = defaultdict(list)
    for rec in records:
        if good(rec, region) and rec.get("wall_seconds"):
            by_scheme[rec["scheme"]].append((float(rec["wall_seconds"]), rec["l1"][region]))
    fits = {}
    for scheme, pts in by_scheme.items():
        fit = loglog_fit([p[0] for p in pts], [p[1] for p in pts])
        if fit:
            fits[scheme] = fit
    return fits


def summarise_test(records: list[dict[str, Any]], test: str, fiducial: int) -> list[str]:
    """Sentences about one test's base runs (one kernel or several), for the report.

    For each kernel and region: the lowest-L1 scheme at the fiducial label, and the lowest L1
    at equal runtime t* (geometric mean of the fiducial runs' wall times) predicted from each
    scheme's log-log fit of L1 against runtime (within or beyond the range of its runs).
    """
    lines: list[str] = []
    runs = [r for r in records if r.get("test") == test and r.get("variant") == BASE]
    for kernel in sorted({str(r.get("kernel")) for r in runs}):
        krun = [r for r in runs if str(r.get("kernel")) == kernel]
        labels = sorted({int(r["n"]) for r in krun})
        fid = fiducial if fiducial in labels else (max(labels) if labels else fiducial)
        for region in REGIONS.get(test, regions_of(krun)):
            at_fid = sorted((r for r in krun if int(r["n"]) == fid and good(r, region)),
                            key=lambda r: r["l1"][region])
            where = f"{kernel}, {region}" if len(REGIONS.get(test, [])) > 1 else kernel
            if at_fid:
                best = at_fid[0]
                rest = ", ".join(f"{r['scheme']} {r['l1'][region]:.3g}" for r in at_fid[1:])
                lines.append(f"{test} ({where}): lowest L1({QUANTITY.get(test, 'Q')}) at the fiducial "
                             f"N = {fid}: {best['scheme']} ({best['l1'][region]:.3g})"
                             + (f"; then {rest}." if rest else "."))
            else:
                lines.append(f"{test} ({where}): no successful run at the fiducial N = {fid}.")
            fits = runtime_fits(krun, region)
            walls = [float(r["wall_seconds"]) for r in krun
                     if int(r["n"]) == fid and good(r, region) and r.get("wall_seconds")]
            if len(fits) >= 1 and walls:
                t_star = float(np.exp(np.mean(np.log(walls))))
                pred = sorted(((10 ** (b + s * math.log10(t_star)), sch, s) for sch, (s, b) in fits.items()))
                text = ", ".join(f"{sch} {v:.3g} (slope {s:+.2f})" for v, sch, s in pred)
                lines.append(f"{test} ({where}): at equal runtime t* = {t_star:.3g} s (from the fits "
                             f"L1 = A t^s): lowest {pred[0][1]}; predicted {text}.")
            else:
                lines.append(f"{test} ({where}): equal-runtime comparison needs at least two "
                             "successful resolutions per scheme (no fit).")
        failed = [r for r in krun if r.get("status") != "ok"]
        for r in failed:
            lines.append(f"{test} ({kernel}): FAILED run {r['label']}: {r.get('reason') or 'no reason given'}.")
    return lines


# ----------------------------------------------------------------------------- provenance
def cpu_model() -> str:
    """The CPU model name from /proc/cpuinfo (and the number of logical CPUs)."""
    model = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.lower().startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model} ({os.cpu_count()} logical CPUs)"


def _git(repo: str, *args: str) -> str:
    try:
        return subprocess.run(["git", "-C", repo, *args], capture_output=True, text=True,
                              timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def provenance(repo: str, configs: list[str], stamp: str | None, threads: set[Any]) -> dict[str, Any]:
    """Git commit (and whether the tree is dirty), CPU, threads, date, engine, config texts."""
    commit = _git(repo, "rev-parse", "HEAD") or "unknown"
    dirty = _git(repo, "status", "--porcelain", "--untracked-files=no")
    return {
        "git_commit": commit + (" (uncommitted changes)" if dirty else ""),
        "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "cpu": cpu_model(),
        "threads": ", ".join(str(t) for t in sorted(threads, key=str)) or "unknown",
        "host": platform.node(),
        "python": platform.python_version(),
        "engine": Path(stamp).read_text(encoding="utf-8").strip() if stamp and Path(stamp).exists() else "unknown",
        "configs": {c: Path(c).read_text(encoding="utf-8") for c in configs if Path(c).exists()},
    }


# ----------------------------------------------------------------------------- figures
FIGURE_RE = re.compile(r"^(profile|convergence)_(?P<test>[a-z]+)_(?P<kernel>[a-z0-9-]+)$")
GLASS_RE = re.compile(r"^glass_energy_(?P<kernel>[a-z0-9-]+)_n(?P<n>\d+)$")


def classify_figures(paths: list[str]) -> dict[str, Any]:
    """{'profile': {(test, kernel): path}, 'convergence': {...}, 'glass': {(kernel, n): path}}."""
    out: dict[str, Any] = {"profile": {}, "convergence": {}, "glass": {}}
    for p in paths:
        stem = Path(p).stem
        m = FIGURE_RE.match(stem)
        if m:
            out[stem.split("_", 1)[0]][(m["test"], m["kernel"])] = p
            continue
        g = GLASS_RE.match(stem)
        if g:
            out["glass"][(g["kernel"], int(g["n"]))] = p
    return out


def scan_figure(records: list[dict[str, Any]], parameter: str, test: str, prefix: Path) -> Path:
    """L1 (each region) and runtime against the scanned value; one line per scheme/kernel/N."""
    from analysis.plots import style
    import matplotlib.pyplot as plt

    style.apply_style()
    regions = [r for r in REGIONS.get(test, regions_of(records))
               if any(r in rec["l1"] for rec in records)] or regions_of(records)
    fig, axs = plt.subplots(1, len(regions) + 1, figsize=(style.COLUMN_WIDTH * (len(regions) + 1) / 2,
                                                          2.0), squeeze=False)
    groups: dict[tuple, list[dict[str, Any]]] = defaultdict(list)
    for rec in records:
        groups[(rec["scheme"], rec["kernel"], int(rec["n"]))].append(rec)
    for k, ((scheme, kernel, n), recs) in enumerate(sorted(groups.items(), key=lambda x: (scheme_rank(x[0][0]), x[0]))):
        recs = sorted(recs, key=lambda r: value_key(r.get("scan_value")))
        colour = style.scheme_colour(scheme, k)
        label = f"{style.scheme_label(scheme)}, N={n}" + (f", {kernel}" if len({g[1] for g in groups}) > 1 else "")
        x = [float(r["scan_value"]) for r in recs]
        for i, region in enumerate(regions):
            y = [r["l1"].get(region) if good(r, region) else np.nan for r in recs]
            axs[0][i].plot(x, y, "o-", color=colour, ms=3, label=label)
            failed = [xv for xv, r in zip(x, recs) if r.get("status") != "ok"]
            if failed:
                axs[0][i].plot(failed, [np.nanmin(y) if np.any(np.isfinite(y)) else 1.0] * len(failed),
                               "x", color=colour, ms=5)
        t = [r.get("wall_seconds") if r.get("status") == "ok" and r.get("wall_seconds") else np.nan for r in recs]
        axs[0][-1].plot(x, t, "s--", color=colour, ms=3, label=label)
    for i, region in enumerate(regions):
        axs[0][i].set_yscale("log")
        axs[0][i].set_ylabel(f"L1({QUANTITY.get(test, 'Q')}) {region}")
        axs[0][i].set_xlabel(parameter)
    axs[0][-1].set_yscale("log")
    axs[0][-1].set_ylabel("Wall-clock time (s)")
    axs[0][-1].set_xlabel(parameter)
    axs[0][0].legend(fontsize=5.5)
    fig.suptitle(f"{test.capitalize()}: scan of {parameter} (x: failed)", fontsize=7.5)
    fig.tight_layout(pad=0.3)
    png = prefix.parent / f"{prefix.name}.png"
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=style.DPI, bbox_inches="tight")
    plt.close(fig)
    return png


# ----------------------------------------------------------------------------- HTML
CSS = """
body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;margin-top:2em}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
td.t,th.t{text-align:left}tr.failed td{background:#fdd}
img{max-width:100%;border:1px solid #eee;margin:0.3em 0}
.figs{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start}.figs figure{margin:0;max-width:520px}
pre{background:#f6f6f6;padding:0.5em;overflow-x:auto;font-size:0.8em}
.summary li{margin:0.2em 0}
"""


def _fmt(value: Any) -> str:
    if value is None or value == "":
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    return str(value)


TEXT_COLUMNS = ("label", "scheme", "kernel", "status")  # left-aligned


def run_table(records: list[dict[str, Any]], regions: list[str], table_id: str,
              scan: bool = False) -> dict[str, Any]:
    """A run table for the template, one row per run; cells carry data-col so that tests can
    read them."""
    cols = (["label", "scheme", "kernel", "n"] + (["scan_value"] if scan else [])
            + [f"l1_{r}" for r in regions] + ["wall_seconds", "steps", "particle_updates",
                                               "threads", "status"])
    heads = {"n": "N", "scan_value": "value", "wall_seconds": "wall (s)", "particle_updates": "updates"}

    def text(rec: dict[str, Any], col: str) -> str:
        if col.startswith("l1_"):
            return _fmt(rec["l1"].get(col[3:]))
        if col == "status":
            return "ok" if rec.get("status") == "ok" else "FAILED" + (
                f": {rec.get('reason')}" if rec.get("reason") else "")
        return _fmt(rec.get(col))

    return {
        "id": table_id,
        "heads": [{"name": heads.get(c, f"L1 {c[3:]}" if c.startswith("l1_") else c),
                   "text_col": c in TEXT_COLUMNS} for c in cols],
        "rows": [{"class": "ok" if rec.get("status") == "ok" else "failed", "label": rec["label"],
                  "cells": [{"col": c, "text": text(rec, c), "text_col": c in TEXT_COLUMNS} for c in cols]}
                 for rec in records],
    }


def _copy_image(path: str, img_dir: Path) -> str:
    """Copy a figure beside the page; return its relative URL."""
    img_dir.mkdir(parents=True, exist_ok=True)
    target = img_dir / Path(path).name
    shutil.copyfile(path, target)
    return f"img/{target.name}"


def render_page(**context: Any) -> str:
    """The page from analysis/templates/report.html.j2 (Jinja2, HTML-escaped)."""
    import jinja2

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(Path(__file__).parent / "templates"),
                             autoescape=True, undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    return env.get_template("report.html.j2").render(css=CSS, **context)


# ----------------------------------------------------------------------------- the report
PROVENANCE_KEYS = ("git_commit", "date", "cpu", "threads", "host", "python")


def build_report(
    study: str,
    title: str,
    records: list[dict[str, Any]],
    figures: list[str],
    out_dir: str | os.PathLike[str],
    fiducials: dict[str, int],
    glass_summaries: list[str] | None = None,
    glass_quality: list[str] | None = None,
    configs: list[str] | None = None,
    engine_stamp: str | None = None,
    repo: str = ".",
    scores_csv: str | None = None,
    stress_records: list[dict[str, Any]] | None = None,
) -> dict[str, Path]:
    """Write index.html, report.pdf (and the scores CSV); return their paths."""
    out = Path(out_dir)
    img_dir = out / "img"
    if img_dir.exists():
        shutil.rmtree(img_dir)
    img_dir.mkdir(parents=True)
    figs = classify_figures(figures)
    threads = {r.get("threads") for r in records if r.get("threads") is not None}
    prov = provenance(repo, configs or [], engine_stamp, threads)
    test_names = [t for t in TEST_ORDER if any(r.get("test") == t for r in records)]
    test_names += sorted({str(r.get("test")) for r in records} - set(test_names))

    n_failed = sum(r.get("status") != "ok" for r in records)
    runs_text = (f"{len(records)} runs, {n_failed} failed" if records or not stress_records
                 else f"no paper-test runs, {len(stress_records)} stress-suite runs")
    failed_runs = [r for r in records if r.get("status") != "ok"]
    pdf_pages: list[tuple[str, Any]] = [("text", [title, f"study {study}: {len(records)} runs, "
                                                   f"{n_failed} failed", f"threads per run: {prov['threads']}",
                                                   f"CPU: {prov['cpu']}", f"date: {prov['date']}",
                                                   f"git commit: {prov['git_commit']}", "", "failed runs:"]
                                                  + [f"  {r['label']}: {r.get('reason')}" for r in failed_runs])]
    all_summaries: dict[str, list[str]] = {}
    tests = []
    for test in test_names:
        base = [r for r in records if r.get("test") == test and r.get("variant") == BASE]
        if not base:
            continue
        fid = int(fiducials.get(test) or max(int(r["n"]) for r in base))
        summary = summarise_test(records, test, fid)
        all_summaries[test] = summary
        shown = []
        for kernel in sorted({str(r.get("kernel")) for r in base}):
            for kind, caption in (("profile", f"{test} profile at the fiducial N = {fid}, {kernel}"),
                                  ("convergence", f"{test}: L1 against N and against runtime, log-log fits, {kernel}")):
                path = figs[kind].get((test, kernel))
                if path and Path(path).exists():
                    shown.append({"src": _copy_image(path, img_dir), "caption": caption})
                    pdf_pages.append(("image", (caption, path)))
        regions = [g for g in REGIONS.get(test, []) if any(g in r["l1"] for r in base)] or regions_of(base)
        tests.append({"name": test, "summary": summary, "figures": shown,
                      "table": run_table(base, regions, f"runs-{test}")})
        pdf_pages.append(("text", [f"{test}: summary"] + summary + [""] + _text_table(base, regions)))

    stress = None
    if stress_records:
        stress, lines = stress_section(stress_records, img_dir)
        pdf_pages.append(("image", ("stress matrix", str(img_dir / "stress_matrix.png"))))
        pdf_pages.append(("text", lines))

    scans = []
    scan_recs = [r for r in records if r.get("variant") != BASE]
    for parameter in sorted({str(r.get("scan_parameter")) for r in scan_recs}):
        for test in [t for t in test_names if any(r.get("test") == t and str(r.get("scan_parameter")) == parameter
                                                   for r in scan_recs)]:
            recs = [r for r in scan_recs if r.get("test") == test and str(r.get("scan_parameter")) == parameter]
            safe = re.sub(r"[^A-Za-z0-9_.-]", "_", f"scan_{parameter}_{test}")
            png = scan_figure(recs, parameter, test, img_dir / safe)
            caption = f"{test}: L1 and runtime against {parameter}"
            regions = [g for g in REGIONS.get(test, []) if any(g in r["l1"] for r in recs)] or regions_of(recs)
            scans.append({"test": test, "parameter": parameter, "src": f"img/{png.name}", "caption": caption,
                          "table": run_table(recs, regions, f"scan-{safe}", scan=True)})
            pdf_pages.append(("image", (caption, str(png))))
            pdf_pages.append(("text", [f"scan {parameter}, {test}"] + _text_table(recs, regions, scan=True)))

    glass_figures = []
    for (kernel, n), path in sorted(figs["glass"].items()):
        caption = f"glass kinetic energy, {kernel}, N = {n}^3"
        glass_figures.append({"src": _copy_image(path, img_dir), "caption": caption})
        pdf_pages.append(("image", (caption, path)))
    glass_cols = ["scheme", "kernel", "n", "status", "wall_seconds", "steps", "threads",
                  "density_rel_scatter", "v_rms_over_sound_speed", "lattice_order"]
    glass_rows = [{c: _fmt(row.get(c)) for c in glass_cols}
                  for row in _glass_rows(glass_summaries or [], glass_quality or [])]

    pdf_pages.append(("text", ["Provenance"] + [f"{k}: {prov[k]}" for k in PROVENANCE_KEYS]
                      + ["", "engine:"] + prov["engine"].splitlines()))
    for name, text in prov["configs"].items():
        pdf_pages.append(("text", [name] + text.splitlines()))

    page = render_page(title=title, study=study, runs_text=runs_text, prov=prov,
                       prov_keys=PROVENANCE_KEYS, failed_runs=failed_runs, tests=tests,
                       stress=stress, scans=scans, glass_figures=glass_figures,
                       glass_cols=glass_cols, glass_rows=glass_rows)
    html_path = out / "index.html"
    write_text(html_path, page)
    pdf_path = out / "report.pdf"
    write_pdf(pdf_path, pdf_pages)
    result = {"html": html_path, "pdf": pdf_path}
    write_json(out / "summary.json", {"summaries": all_summaries, "provenance": {
        k: v for k, v in prov.items() if k != "configs"}}, indent=1)
    if scores_csv:
        write_scores_csv(scores_csv, records)
        result["csv"] = Path(scores_csv)
    return result


def stress_section(records: list[dict[str, Any]], img_dir: Path) -> tuple[dict[str, Any], list[str]]:
    """The stress-suite section (template context) and its PDF text lines."""
    from analysis import stress_matrix as sm

    sm.matrix_figure(records, img_dir / "stress_matrix")
    tally = ", ".join(f"{v} {k}" for k, v in sm.counts(records).items())
    fails = sm.failure_lines(records)
    section = {"count": len(records), "tally": tally, "scenes": sm.scene_lines(records),
               "matrix": sm.matrix_table(records), "failures": fails,
               "walls": [r["wall_seconds"] for r in records if isinstance(r.get("wall_seconds"), (int, float))]}
    lines = ["Stress suite", tally, ""] + sm.scene_lines(records) + [""] + [
        f"{r['scene']:<15}{r['scheme']:<11}{r['kernel']:<15}{sm.cell_text(r)}" for r in records
    ] + ["", "failures:"] + fails
    return section, lines


def _glass_rows(summaries: list[str], qualities: list[str]) -> list[dict[str, Any]]:
    """One row per glass run: run_summary fields and the glass-quality numbers."""
    quality: dict[tuple[str, str, int], dict[str, Any]] = {}
    for q in qualities:
        m = re.search(r"glass/([^/]+)/([^/]+)/quality_(\d+)\.json$", str(q))
        if m and Path(q).exists():
            quality[(m[1], m[2], int(m[3]))] = json.loads(Path(q).read_text(encoding="utf-8"))
    rows = []
    for s in summaries:
        m = re.search(r"glass/([^/]+)/([^/]+)/n(\d+)/run_summary\.json$", str(s))
        if not m or not Path(s).exists():
            continue
        summary = json.loads(Path(s).read_text(encoding="utf-8"))
        key = (m[1], m[2], int(m[3]))
        row = {"scheme": key[0], "kernel": key[1], "n": key[2], "status": summary.get("status"),
               "wall_seconds": summary.get("wall_seconds"), "steps": summary.get("steps"),
               "threads": summary.get("threads")}
        row.update({k: quality.get(key, {}).get(k) for k in
                    ("density_rel_scatter", "v_rms_over_sound_speed", "lattice_order")})
        rows.append(row)
    rows.sort(key=lambda r: (scheme_rank(r["scheme"]), r["scheme"], r["kernel"], r["n"]))
    return rows


def _text_table(records: list[dict[str, Any]], regions: list[str], scan: bool = False) -> list[str]:
    """Monospace text rows of a run table (for the PDF)."""
    head = f"{'scheme':<11}{'kernel':<15}{'N':>4}" + (f"{'value':>9}" if scan else "") + "".join(
        f"{('L1 ' + g)[:12]:>13}" for g in regions) + f"{'wall s':>10}{'steps':>8}  status"
    lines = [head]
    for r in records:
        line = f"{str(r['scheme']):<11}{str(r['kernel']):<15}{int(r['n']):>4}"
        if scan:
            line += f"{str(r.get('scan_value')):>9}"
        line += "".join(f"{_fmt(r['l1'].get(g)):>13}" for g in regions)
        line += f"{_fmt(r.get('wall_seconds')):>10}{_fmt(r.get('steps')):>8}  "
        line += "ok" if r.get("status") == "ok" else f"FAILED {r.get('reason') or ''}"
        lines.append(line)
    return lines


def write_pdf(path: Path, pages: list[tuple[str, Any]]) -> None:
    """A PDF with matplotlib's PdfPages: text pages (monospace) and one figure per page."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    from matplotlib.backends.backend_pdf import PdfPages

    with atomic_path(path) as tmp:
        with PdfPages(tmp) as pdf:
            for kind, content in pages:
                fig = plt.figure(figsize=(8.27, 11.69))  # A4 portrait
                if kind == "text":
                    lines = [str(x) for x in content]
                    chunks = [lines[i:i + 70] for i in range(0, max(len(lines), 1), 70)] or [[]]
                    plt.close(fig)
                    for chunk in chunks:
                        fig = plt.figure(figsize=(8.27, 11.69))
                        fig.text(0.05, 0.97, "\n".join(_wrap(l) for l in chunk), va="top", ha="left",
                                 family="monospace", fontsize=6.5)
                        pdf.savefig(fig)
                        plt.close(fig)
                    continue
                caption, image = content
                ax = fig.add_axes([0.05, 0.1, 0.9, 0.82])
                ax.imshow(mpimg.imread(image))
                ax.axis("off")
                fig.text(0.5, 0.95, caption, ha="center", fontsize=10)
                pdf.savefig(fig)
                plt.close(fig)


def _wrap(line: str, width: int = 150) -> str:
    return "\n".join(line[i:i + width] for i in range(0, len(line), width)) if len(line) > width else line


# ----------------------------------------------------------------------------- CLI
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the report sub-command."""
    parser.add_argument("--study", required=True, help="study name (results/<study>/)")
    parser.add_argument("--title", default="SPH Arena study")
    parser.add_argument("--records", nargs="*", default=[], help="score records (JSON)")
    parser.add_argument("--stress-records", nargs="*", default=[],
                        help="stress-classify records (JSON): adds the stress-suite section")
    parser.add_argument("--stress-known", help="stress/known.yaml: explanations of the failing stress cells")
    parser.add_argument("--figures", nargs="*", default=[], help="profile_/convergence_/glass_energy_ PNGs")
    parser.add_argument("--glass-summaries", nargs="*", default=[], help="glass runs' run_summary.json")
    parser.add_argument("--glass-quality", nargs="*", default=[], help="ics glass-quality JSON files")
    parser.add_argument("--configs", nargs="*", default=[], help="config files shown in the provenance")
    parser.add_argument("--engine-stamp", help="results/<study>/engine.version")
    parser.add_argument("--fiducial", nargs="*", default=[], help="TEST=N fiducial labels")
    parser.add_argument("--repo", default=str(Path(__file__).resolve().parents[1]),
                        help="git repository (for the commit; default: the one holding analysis/)")
    parser.add_argument("--out-dir", required=True, help="report directory (index.html, report.pdf)")
    parser.add_argument("--scores-csv", help="also write the one-row-per-run scores CSV here")


def run_cli(args: argparse.Namespace) -> int:
    """Build the report."""
    fiducials = {}
    for item in args.fiducial:
        test, _, n = item.partition("=")
        fiducials[test] = int(n)
    records = load_records(args.records)
    stress = None
    if args.stress_records:
        from analysis.stress_matrix import load_stress_records

        stress = load_stress_records(args.stress_records, args.stress_known)
    paths = build_report(args.study, args.title, records, args.figures, args.out_dir, fiducials,
                         args.glass_summaries, args.glass_quality, args.configs, args.engine_stamp,
                         args.repo, args.scores_csv, stress_records=stress)
    for kind, path in paths.items():
        print(f"report: wrote {kind} {path}")
    return 0
