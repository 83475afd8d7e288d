"""The study report, rebuilt from saved runs only.

:func:`write_report` reads ``OUT/study.json`` (if present) and
``OUT/runs/<id>/{metrics.json,run.json,log.parquet,failed.json}`` and
writes

* ``OUT/figures/*.png`` (see :mod:`sprayer_drake.figures`);
* ``OUT/report.md``, which references the figures;
* ``OUT/report.html``, self-contained (figures embedded as base64 PNG, no
  external files, no network).

Contents: the study definition; the paper's Table 3 beside ours with the
baseline -> variant changes and whether our change has the paper's sign;
stroke coverage against the paper's 81.0 % / 95.4 %; ISO 2631-1 comfort
beside the paper's equation 1; the figures; every metric; run times and
versions; failed runs with their errors; and a Discussion generated from
the numbers.
"""

from __future__ import annotations

import base64
import html
import json
import math
import platform
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from sprayer_drake import figures as F
from sprayer_drake.errors import InputError
from sprayer_drake.study import (
    REPLAY_FILE,
    BASELINE,
    FAILED_FILE,
    Comparison,
    infer_comparisons,
    run_status,
    versions,
)

TABLE3_METRICS = ("max_tire_load_N", "rms_accel_comfort_m_s2",
                  "boom_height_std_mm")
COVERAGE_METRICS = {"stroke_in_range_pct_101_6": 101.6,
                    "stroke_in_range_pct_152_4": 152.4}
METRIC_LABELS = {
    "max_tire_load_N": "Maximum vertical tire load [N]",
    "rms_accel_comfort_m_s2": "RMS acceleration comfort, eq. 1 [m/s²]",
    "boom_height_std_mm": "Boom height std, right outer sensor [mm]",
    "stroke_in_range_pct_101_6": "Stroke within ±101.6 mm [%]",
    "stroke_in_range_pct_152_4": "Stroke within ±152.4 mm [%]",
    "iso2631_av_m_s2": "ISO 2631-1 vibration total value a_v [m/s²]",
}
PAPER_FIGURES = {
    "single_ramp": {"stroke": "8", "roll": "10", "pitch": "11"},
    "aggressive": {"stroke": "12", "roll": "14", "pitch": "15",
                   "velocity": "13", "boom": "16"},
}
WIDE_TABLE_RUNS = 12
"""With more finished runs, 'All metrics' lists runs as rows (headline
metrics only) instead of one column per run."""
CLOSE_PCT = 10.0
"""A value within this many percent of the paper's 'agrees'."""
SCENARIO_SUMMARY_FIELDS = ("suspension", "terrain", "speed_m_s",
                           "duration_s", "boom_control",
                           "boom_target_height_m", "metrics_start_s")


# --------------------------------------------------------------------------
# Saved runs
# --------------------------------------------------------------------------

@dataclass
class SavedRun:
    """One run as saved under ``OUT/runs/<id>``."""

    id: str
    folder: Path
    status: str                      # 'ok', 'failed', 'missing'
    scenario: dict = field(default_factory=dict)
    metrics: dict | None = None
    info: dict | None = None         # run.json
    failure: dict | None = None      # failed.json
    _log: Any = None

    @property
    def suspension(self) -> str:
        return str(self.scenario.get("suspension", "?"))

    @property
    def terrain(self) -> str:
        return str(self.scenario.get("terrain", "?"))

    @property
    def start_s(self) -> float:
        return float(self.scenario.get("metrics_start_s", 5.0))

    def log(self) -> pd.DataFrame | None:
        if self.status != "ok":
            return None
        if self._log is None:
            path = self.folder / "log.parquet"
            self._log = pd.read_parquet(path) if path.is_file() else False
        return self._log if self._log is not False else None

    def metric(self, name: str) -> float | None:
        if not self.metrics or name not in self.metrics:
            return None
        value = self.metrics[name]
        return float(value) if isinstance(value, (int, float)) else None


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def load_saved(out_dir: str | Path) -> tuple[dict, list[SavedRun]]:
    """The study definition and the saved runs of ``OUT``.

    Without ``study.json``, the runs are the folders under ``OUT/runs``
    and the comparisons are inferred. InputError if there is no run."""
    out = Path(out_dir)
    if not out.is_dir():
        raise InputError("folder does not exist", source=str(out))
    study = _read_json(out / "study.json")
    runs_dir = out / "runs"
    if study is not None:
        entries = [(r["id"], r.get("scenario") or {}) for r in
                   study.get("runs", [])]
    else:
        entries = [(d.name, {}) for d in sorted(runs_dir.iterdir())
                   if d.is_dir()] if runs_dir.is_dir() else []
    runs = []
    for run_id, scenario in entries:
        folder = runs_dir / run_id
        run = SavedRun(run_id, folder, run_status(folder), dict(scenario))
        if run.status == "ok":
            run.metrics = _read_json(folder / "metrics.json")
            run.info = _read_json(folder / "run.json")
        elif run.status == "failed":
            run.failure = _read_json(folder / FAILED_FILE) or {}
        saved = (run.info or run.failure or {}).get("scenario")
        if not run.scenario and isinstance(saved, dict):
            run.scenario = saved
        runs.append(run)
    if not any(r.status in ("ok", "failed") for r in runs):
        raise InputError(f"no runs found (expected {runs_dir}/<id>/"
                         "metrics.json or failed.json; run a study first)",
                         source=str(out))
    if study is None:
        study = {"name": out.name, "description": "", "source": None,
                 "defaults": {}, "paper": {},
                 "runs": [{"id": r.id, "scenario_given": {}}
                          for r in runs]}
        study["comparisons"] = [
            {"baseline": c.baseline, "variant": c.variant}
            for c in infer_comparisons([(r.id, r.scenario) for r in runs
                                        if r.scenario])]
        study["comparisons_inferred"] = True
    return study, runs


# --------------------------------------------------------------------------
# Numbers and words
# --------------------------------------------------------------------------

def fmt(value: float | None, unit_hint: str = "") -> str:
    """A number for a table: thousands with separators, small with 3
    significant digits; None -> em dash."""
    if value is None or (isinstance(value, float) and not math.isfinite(
            value)):
        return "—" if value is None else str(value)
    a = abs(value)
    if a >= 1000:
        return f"{value:,.0f}"
    if a >= 100:
        return f"{value:.1f}"
    if a >= 1:
        return f"{value:.2f}"
    if a == 0:
        return "0"
    return f"{value:.3g}"


def pct(value: float | None) -> str:
    return "—" if value is None else f"{value:+.1f} %"


def rel_change(a: float | None, b: float | None) -> float | None:
    """(b - a) / |a| in percent; None if undefined."""
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
        return None
    if a == 0:
        return None
    return 100.0 * (b - a) / abs(a)


def _sign(x: float) -> int:
    return (x > 0) - (x < 0)


def same_sign(ours: float | None, paper: float | None) -> str:
    if ours is None or paper is None:
        return "—"
    return "yes" if _sign(ours) == _sign(paper) else "no"


def _agreement(ours: float, paper: float) -> str:
    dev = rel_change(paper, ours)
    if dev is None:
        return f"ours {fmt(ours)} vs the paper's {fmt(paper)}"
    if abs(dev) <= CLOSE_PCT:
        return (f"ours {fmt(ours)} vs the paper's {fmt(paper)}: agrees "
                f"within {CLOSE_PCT:g} % ({dev:+.1f} %)")
    if ours > 0 and paper > 0 and (ours / paper >= 2 or paper / ours >= 2):
        ratio = ours / paper
        word = f"ours is {ratio:.1f} times the paper's" if ratio >= 1 else \
            f"the paper's is {1 / ratio:.1f} times ours"
        return f"ours {fmt(ours)} vs the paper's {fmt(paper)}: {word}"
    return (f"ours {fmt(ours)} vs the paper's {fmt(paper)}: differs by "
            f"{dev:+.1f} %")


def _label(metric: str) -> str:
    return METRIC_LABELS.get(metric, metric)


def comfort_reaction(a: float | None) -> str:
    from sprayer_drake.comfort import comfort_reaction as reaction

    if a is None or not math.isfinite(a) or a < 0:
        return "—"
    return reaction(a)


# --------------------------------------------------------------------------
# A small document model rendered to Markdown and HTML
# --------------------------------------------------------------------------

@dataclass
class FigureEntry:
    name: str          # file name in OUT/figures
    caption: str
    png: bytes


class Document:
    def __init__(self):
        self.blocks: list[tuple] = []

    def h(self, level: int, text: str):
        self.blocks.append(("h", level, text))

    def p(self, text: str):
        self.blocks.append(("p", text))

    def items(self, items: list[str]):
        if items:
            self.blocks.append(("list", items))

    def table(self, headers: list[str], rows: list[list[str]]):
        self.blocks.append(("table", headers, rows))

    def code(self, text: str, lang: str = ""):
        self.blocks.append(("code", text, lang))

    def links(self, links: list[tuple[str, str]]):
        """(text, relative href) pairs, as a list of links."""
        if links:
            self.blocks.append(("links", links))

    def figure(self, entry: FigureEntry):
        self.blocks.append(("fig", entry))

    def markdown(self) -> str:
        out = []
        for block in self.blocks:
            kind = block[0]
            if kind == "h":
                out.append("#" * block[1] + " " + block[2])
            elif kind == "p":
                out.append(block[1])
            elif kind == "list":
                out.append("\n".join(f"- {item}" for item in block[1]))
            elif kind == "table":
                def row(cells):
                    return "| " + " | ".join(
                        str(c).replace("|", "\\|").replace("\n", " ")
                        for c in cells) + " |"
                lines = [row(block[1]),
                         "|" + "|".join("---" for _ in block[1]) + "|"]
                lines += [row(r) for r in block[2]]
                out.append("\n".join(lines))
            elif kind == "code":
                out.append(f"```{block[2]}\n{block[1].rstrip()}\n```")
            elif kind == "links":
                out.append("\n".join(f"- [{text}]({href})"
                                     for text, href in block[1]))
            elif kind == "fig":
                entry = block[1]
                out.append(f"![{entry.caption}](figures/{entry.name})\n\n"
                           f"*{entry.caption}*")
        return "\n\n".join(out) + "\n"

    def html(self, title: str) -> str:
        esc = html.escape
        body = []
        for block in self.blocks:
            kind = block[0]
            if kind == "h":
                body.append(f"<h{block[1]}>{esc(block[2])}</h{block[1]}>")
            elif kind == "p":
                body.append(f"<p>{esc(block[1])}</p>")
            elif kind == "list":
                body.append("<ul>" + "".join(f"<li>{esc(i)}</li>"
                                             for i in block[1]) + "</ul>")
            elif kind == "table":
                head = "".join(f"<th>{esc(str(c))}</th>" for c in block[1])
                rows = "".join(
                    "<tr>" + "".join(f"<td>{esc(str(c))}</td>" for c in r)
                    + "</tr>" for r in block[2])
                body.append(f"<table><thead><tr>{head}</tr></thead>"
                            f"<tbody>{rows}</tbody></table>")
            elif kind == "code":
                body.append(f"<pre><code>{esc(block[1].rstrip())}"
                            "</code></pre>")
            elif kind == "links":
                body.append("<ul>" + "".join(
                    f'<li><a href="{esc(href)}">{esc(text)}</a></li>'
                    for text, href in block[1]) + "</ul>")
            elif kind == "fig":
                entry = block[1]
                data = base64.b64encode(entry.png).decode("ascii")
                body.append(
                    f'<figure><img alt="{esc(entry.caption)}" '
                    f'src="data:image/png;base64,{data}">'
                    f"<figcaption>{esc(entry.caption)}</figcaption>"
                    "</figure>")
        style = (
            "body{font-family:sans-serif;max-width:1100px;margin:2em auto;"
            "padding:0 1em;color:#222;line-height:1.45}"
            "table{border-collapse:collapse;margin:1em 0;font-size:90%}"
            "th,td{border:1px solid #bbb;padding:3px 8px;text-align:right}"
            "th{background:#eee}td:first-child,th:first-child"
            "{text-align:left}"
            "pre{background:#f5f5f5;padding:.8em;overflow-x:auto}"
            "figure{margin:1.5em 0}img{max-width:100%}"
            "figcaption{font-size:90%;color:#444}")
        return ("<!DOCTYPE html>\n<html lang=\"en\"><head>"
                "<meta charset=\"utf-8\">"
                f"<title>{esc(title)}</title><style>{style}</style></head>"
                "<body>\n" + "\n".join(body) + "\n</body></html>\n")


# --------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------

def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "x"


def _groups(study: dict, runs: list[SavedRun]
            ) -> list[tuple[str, str, list[SavedRun], str]]:
    """(key, heading, runs, terrain): each comparison, then the remaining
    runs grouped by terrain. Sweep points are left out (the sweep section
    summarises them) unless they are in a comparison."""
    by_id = {r.id: r for r in runs}
    groups = []
    used = {r["id"] for r in study.get("runs", []) if "sweep" in r}
    for c in study.get("comparisons") or []:
        b, v = by_id.get(c["baseline"]), by_id.get(c["variant"])
        if b is None or v is None:
            continue
        used.update((b.id, v.id))
        groups.append((_safe(f"{b.id}_vs_{v.id}"),
                       f"{b.id} vs {v.id} ({b.terrain})", [b, v], b.terrain))
    rest: dict[str, list[SavedRun]] = {}
    for r in runs:
        if r.id not in used and r.status in ("ok", "failed"):
            rest.setdefault(r.terrain, []).append(r)
    for terrain, members in rest.items():
        groups.append((_safe(f"runs_{terrain}"),
                       f"{', '.join(m.id for m in members)} ({terrain})",
                       members, terrain))
    return groups


def _paper_coverage(study: dict, run_id: str) -> dict[float, float]:
    values = (study.get("paper") or {}).get(run_id) or {}
    return {limit: values[m] for m, limit in COVERAGE_METRICS.items()
            if m in values}


def build_figures(study: dict, runs: list[SavedRun]) -> list[FigureEntry]:
    entries = []
    for key, heading, members, terrain in _groups(study, runs):
        logs = {m.id: m.log() for m in members}
        if not any(log is not None for log in logs.values()):
            continue
        cfg = " vs ".join(dict.fromkeys(m.suspension for m in members))
        refs = PAPER_FIGURES.get(terrain, {})
        start = min(m.start_s for m in members)

        def ref(kind):
            return f" (cf. paper fig. {refs[kind]})" if kind in refs else ""

        targets = {m.scenario.get("boom_target_height_m") for m in members
                   if m.scenario.get("boom_control", False)}
        target_mm = (1e3 * targets.pop() if len(targets) == 1
                     and None not in targets else None)
        specs = [
            ("stroke_FR", F.stroke_figure(
                logs, "FR", title=f"FR suspension stroke on {terrain}: "
                                  f"{cfg}"),
             f"FR suspension stroke on {terrain}, {cfg}; hard stops at "
             f"±101.6 mm{ref('stroke')}."),
            ("roll", F.roll_figure(
                logs, title=f"Chassis roll and roll rate on {terrain}: "
                            f"{cfg}"),
             f"Chassis roll and roll rate on {terrain}{ref('roll')}."),
            ("pitch", F.pitch_figure(
                logs, title=f"Chassis pitch and pitch rate on {terrain}: "
                            f"{cfg}"),
             f"Chassis pitch and pitch rate on {terrain}{ref('pitch')}."),
            ("stroke_velocity", F.stroke_velocity_figure(
                logs, start_s=start,
                title=f"Stroke velocities, all corners, on {terrain}"),
             f"Distribution of stroke velocities over all four corners on "
             f"{terrain}, over the metrics window{ref('velocity')}."),
            ("boom_height_R_outer", F.boom_height_figure(
                logs, "R_outer", target_mm=target_mm,
                title=f"Boom height at the right outer sensor on {terrain}"),
             f"Boom height at the right outer sensor on {terrain}"
             + (f", target {target_mm:g} mm" if target_mm else "")
             + f"{ref('boom')}."),
            ("cylinder_force", F.cylinder_force_figure(
                logs, title=f"Strut (cylinder) force per corner on "
                            f"{terrain}"),
             f"Force along each strut on {terrain}: air spring + damper + "
             "hard stop in the baseline, the free-floating cylinder's "
             "force in the optimized configuration."),
            ("opt_tire_load", F.opt_tire_load_figure(
                {m.id: m.log() for m in members
                 if m.suspension != BASELINE},
                title=f"Optimization tire load per corner on {terrain}"),
             f"Vertical load on the optimization tires on {terrain} "
             "(zero: lifted off, the method's weakness; paper fig. 5)."),
            ("stroke_coverage", F.stroke_coverage_figure(
                logs, start_s=start,
                paper={m.id: _paper_coverage(study, m.id) for m in members},
                title=f"Stroke coverage on {terrain}"),
             f"Share of time with |stroke| <= L on {terrain} over the metrics"
             " window, all corners "
             "pooled (solid) and FR alone (dotted); dots: the paper's "
             "values."),
        ]
        for kind, fig, caption in specs:
            if fig is None:
                continue
            entries.append(FigureEntry(f"{kind}__{key}.png",
                                       f"{heading}: {caption}",
                                       F.png_bytes(fig)))
    return entries


# --------------------------------------------------------------------------
# The report
# --------------------------------------------------------------------------

def _definition_yaml(study: dict) -> str:
    data = {"name": study.get("name")}
    if study.get("description"):
        data["description"] = study["description"]
    if study.get("defaults"):
        data["defaults"] = study["defaults"]
    data["runs"] = []
    for r in study.get("runs", []):
        item = {"id": r["id"]}
        if r.get("description"):
            item["description"] = r["description"]
        if r.get("scenario_given"):
            item["scenario"] = r["scenario_given"]
        data["runs"].append(item)
    if study.get("comparisons") and not study.get("comparisons_inferred"):
        data["comparisons"] = study["comparisons"]
    if study.get("paper"):
        data["paper"] = study["paper"]
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True,
                          width=78)


def _comparisons(study: dict, by_id: dict) -> list[Comparison]:
    return [Comparison(c["baseline"], c["variant"])
            for c in study.get("comparisons") or []
            if c["baseline"] in by_id and c["variant"] in by_id]


def _paper(study: dict, run_id: str, metric: str) -> float | None:
    value = ((study.get("paper") or {}).get(run_id) or {}).get(metric)
    return float(value) if value is not None else None


def _why_missing(run: SavedRun, metric: str) -> str:
    if run.status == "failed":
        return f"{run.id} failed"
    if run.status == "missing":
        return f"{run.id} has not been run"
    return f"{run.id} has no metric {metric}"


def _fr_coverage(run: SavedRun, limit: float) -> float | None:
    log = run.log()
    if log is None or "stroke_FR_mm" not in log.columns:
        return None
    return float(F.stroke_coverage(log, [limit], run.start_s, ("FR",))[0])


def write_report(out_dir: str | Path) -> dict[str, Path]:
    """Rebuild ``OUT/report.html``, ``OUT/report.md`` and ``OUT/figures``
    from the saved runs; return their paths. InputError if OUT holds no
    runs."""
    from sprayer_drake.files import atomic_write_bytes

    out = Path(out_dir)
    study, runs = load_saved(out)
    by_id = {r.id: r for r in runs}
    comparisons = _comparisons(study, by_id)
    paper = study.get("paper") or {}
    name = study.get("name") or out.name
    doc = Document()
    discussion: list[str] = []

    # -- header and definition ---------------------------------------------
    doc.h(1, f"Study {name}")
    if study.get("description"):
        doc.p(study["description"])
    n_ok = sum(r.status == "ok" for r in runs)
    n_failed = sum(r.status == "failed" for r in runs)
    n_missing = sum(r.status == "missing" for r in runs)
    doc.p(f"{len(runs)} runs: {n_ok} finished, {n_failed} failed, "
          f"{n_missing} not run. Built from the saved runs in "
          f"{out.name}/runs by sprayer_drake.report; paper values are from "
          "Adams, Darr & Shah, J. ASABE 66(1) 2023 (Table 3 and the text).")

    doc.h(2, "Study definition")
    if study.get("source"):
        doc.p(f"Source: {study['source']}. The fully resolved scenarios are "
              "in study.json and each run's run.json.")
    doc.code(_definition_yaml(study), "yaml")
    headers = ["run", "status"] + [f for f in SCENARIO_SUMMARY_FIELDS]
    doc.table(headers, [[r.id, r.status] + [
        str(r.scenario.get(f, "—")) for f in SCENARIO_SUMMARY_FIELDS]
        for r in runs])
    if comparisons:
        how = "inferred (same scenario apart from suspension)" if study.get(
            "comparisons_inferred") else "as given in the study"
        doc.p("Comparisons (" + how + "): " + "; ".join(
            f"{c.baseline} → {c.variant}" for c in comparisons) + ".")

    # -- Table 3 -----------------------------------------------------------
    doc.h(2, "Table 3: tire load, comfort, boom height")
    agree_sign, total_sign = 0, 0
    close_values, total_values = 0, 0
    if not comparisons:
        doc.p("The study has no baseline → variant comparison, so no "
              "relative change can be formed; the Table 3 metrics per run:")
    for c in comparisons:
        b, v = by_id[c.baseline], by_id[c.variant]
        extra = [m for m in {**paper.get(b.id, {}), **paper.get(v.id, {})}
                 if m not in TABLE3_METRICS and m not in COVERAGE_METRICS]
        rows = []
        for m in (*TABLE3_METRICS, *extra):
            ob, ov = b.metric(m), v.metric(m)
            pb, pv = _paper(study, b.id, m), _paper(study, v.id, m)
            oc, pc = rel_change(ob, ov), rel_change(pb, pv)
            rows.append([_label(m), fmt(ob), fmt(pb), fmt(ov), fmt(pv),
                         pct(oc), pct(pc), same_sign(oc, pc)])
            # Discussion, per metric with published values.
            if pb is None and pv is None:
                continue
            parts = []
            if pc is not None:
                total_sign += 1
                if oc is None:
                    missing = [_why_missing(r, m) for r, o in
                               ((b, ob), (v, ov)) if o is None]
                    parts.append(f"the paper goes {fmt(pb)} → {fmt(pv)} "
                                 f"({pct(pc)}); ours cannot be formed ("
                                 + "; ".join(missing or ["zero baseline"])
                                 + ")")
                else:
                    agrees = _sign(oc) == _sign(pc)
                    agree_sign += agrees
                    if agrees:
                        direction = "the same direction"
                    elif _sign(oc) == 0:
                        direction = "ours does not change"
                    elif _sign(pc) == 0:
                        direction = "the paper's does not change, ours does"
                    else:
                        direction = "the opposite direction"
                    text = (f"the paper goes {fmt(pb)} → {fmt(pv)} "
                            f"({pct(pc)}), we go {fmt(ob)} → {fmt(ov)} "
                            f"({pct(oc)}): {direction}")
                    if agrees and pc != 0:
                        text += (f", our change is {abs(oc / pc):.2f} times "
                                 "the paper's")
                    if 0 < abs(oc) < 1.0:
                        text += " (our change is below 1 %, i.e. "\
                                "practically none)"
                    parts.append(text)
            for run, o, p_ in ((b, ob, pb), (v, ov, pv)):
                if p_ is None:
                    continue
                total_values += 1
                if o is None:
                    parts.append(f"{run.id}: no value of ours "
                                 f"({_why_missing(run, m)})")
                    continue
                dev = rel_change(p_, o)
                close_values += dev is not None and abs(dev) <= CLOSE_PCT
                parts.append(f"{run.id}: {_agreement(o, p_)}")
            discussion.append(f"{_label(m)}, {b.id} → {v.id}: "
                              + "; ".join(parts) + ".")
        doc.h(3, f"{b.id} → {v.id} ({b.terrain})")
        doc.table(["metric", f"ours {b.id}", f"paper {b.id}",
                   f"ours {v.id}", f"paper {v.id}", "our change",
                   "paper change", "same sign"], rows)
    doc.p("All Table 3 metrics per run (ours, paper in parentheses):")
    doc.table(["run"] + [_label(m) for m in TABLE3_METRICS], [
        [r.id] + [fmt(r.metric(m)) + (
            f" ({fmt(_paper(study, r.id, m))})"
            if _paper(study, r.id, m) is not None else "")
            for m in TABLE3_METRICS] for r in runs])
    flagged: dict[str, list[str]] = {}     # caveat -> the runs it is on
    for r in runs:
        for c in (r.info or {}).get("numerics_caveats", []):
            flagged.setdefault(c, []).append(r.id)
    if flagged:
        doc.p("Numerics: the measured convergence studies do not cover "
              "every run's settings:")
        doc.items([f"{', '.join(ids)}: {c}" for c, ids in flagged.items()])
    doc.p("Windows: metrics use t >= metrics_start_s (5 s: the end of the "
          "stationary initialisation); the paper does not state its window. "
          "Changes are (variant - baseline) / |baseline|.")

    # -- stroke coverage ----------------------------------------------------
    doc.h(2, "Stroke coverage (share of time within ±L)")
    rows = []
    for r in runs:
        row = [r.id]
        for m, limit in COVERAGE_METRICS.items():
            row += [fmt(r.metric(m)), fmt(_fr_coverage(r, limit)),
                    fmt(_paper(study, r.id, m))]
        rows.append(row)
    doc.table(["run", "±101.6 mm, all corners [%]", "±101.6 mm, FR [%]",
               "paper ±101.6 mm [%]", "±152.4 mm, all corners [%]",
               "±152.4 mm, FR [%]", "paper ±152.4 mm [%]"], rows)
    doc.p("The metric (stroke_in_range_pct_*) pools all four corners; FR "
          "alone is shown too"
          + (": the paper's shares follow its FR figure 12 and it does not "
             "say whether they pool the corners." if any(
                 _paper_coverage(study, r.id) for r in runs) else "."))
    for r in runs:
        for m, limit in COVERAGE_METRICS.items():
            p_ = _paper(study, r.id, m)
            if p_ is None:
                continue
            total_values += 1
            ours, fr = r.metric(m), _fr_coverage(r, limit)
            if ours is None:
                discussion.append(f"Stroke within ±{limit:g} mm, {r.id}: the "
                                  f"paper has {p_:g} %; we have no value ("
                                  f"{_why_missing(r, m)}).")
                continue
            close = abs(ours - p_) <= 0.1 * p_
            close_values += close
            discussion.append(
                f"Stroke within ±{limit:g} mm, {r.id}: the paper has "
                f"{p_:g} %, we have {ours:.1f} % over all corners"
                + (f" and {fr:.1f} % at FR" if fr is not None else "")
                + f" ({ours - p_:+.1f} points over all corners: "
                + ("agrees within 10 %" if close else "differs") + ").")

    # -- comfort ------------------------------------------------------------
    doc.h(2, "Operator comfort: ISO 2631-1 beside the paper's equation 1")
    rows = []
    for r in runs:
        eq1, av = r.metric("rms_accel_comfort_m_s2"), r.metric(
            "iso2631_av_m_s2")
        rows.append([r.id, fmt(eq1),
                     fmt(_paper(study, r.id, "rms_accel_comfort_m_s2")),
                     fmt(av), fmt(r.metric("iso2631_awx_m_s2")),
                     fmt(r.metric("iso2631_awy_m_s2")),
                     fmt(r.metric("iso2631_awz_m_s2")),
                     fmt(None if eq1 in (None, 0) or av is None
                         else av / eq1),
                     comfort_reaction(av), comfort_reaction(eq1)])
    doc.table(["run", "eq. 1 (unweighted) [m/s²]", "paper eq. 1 [m/s²]",
               "ISO a_v [m/s²]", "a_wx", "a_wy", "a_wz", "a_v / eq. 1",
               "ISO Annex C reading of a_v", "Annex C reading of eq. 1"],
              rows)
    doc.p("Equation 1 is the root sum of squares of the RMS of the zero-mean,"
          " unweighted cab accelerations (the paper's metric). a_v is the "
          "ISO 2631-1 vibration total value: frequency-weighted (Wd, Wd, Wk)"
          ", multiplying factors 1."
          + (" The paper calls both of its equation-1 values (1.50 and "
             "2.19 m/s²) 'very uncomfortable' by ISO 2631-1." if any(
                 _paper(study, r.id, "rms_accel_comfort_m_s2") is not None
                 for r in runs) else ""))
    comfort_notes = []
    for r in runs:
        eq1, av = r.metric("rms_accel_comfort_m_s2"), r.metric(
            "iso2631_av_m_s2")
        if eq1 is None or av is None:
            continue
        comfort_notes.append(
            f"{r.id}: a_v {fmt(av)} m/s² is {100 * av / eq1:.0f} % of its "
            f"equation-1 value {fmt(eq1)} m/s² (a_v reads "
            f"'{comfort_reaction(av)}', equation 1 would read "
            f"'{comfort_reaction(eq1)}')" if eq1 > 0 else
            f"{r.id}: equation 1 is 0")
    if comfort_notes:
        discussion.append("Comfort, weighted vs unweighted: "
                          + "; ".join(comfort_notes) + ".")

    # -- trajectory-optimisation cross-check ---------------------------------
    from sprayer_drake.crosscheck import write_section
    crosscheck_entries = write_section(doc, study, by_id, discussion)

    # -- sweep, sensitivity, comfort vs boom stability ----------------------
    from sprayer_drake import sweep_report
    crosscheck_entries += sweep_report.write_section(doc, study, by_id,
                                                     discussion)

    # -- figures -------------------------------------------------------------
    doc.h(2, "Figures")
    entries = build_figures(study, runs)

    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    names = {entry.name for entry in crosscheck_entries}
    for entry in crosscheck_entries:
        atomic_write_bytes(fig_dir / entry.name, entry.png)
    for entry in entries:
        atomic_write_bytes(fig_dir / entry.name, entry.png)
        names.add(entry.name)
        doc.figure(entry)
    for old in fig_dir.glob("*.png"):
        if old.name not in names:
            old.unlink()
    if not entries and study.get("sweep"):
        doc.p("No time-series figure: sweep runs are summarised in the "
              "sweep section above.")
    elif not entries:
        doc.p("No figure: no run has a saved log.")

    # -- all metrics -----------------------------------------------------
    doc.h(2, "All metrics")
    done = [r for r in runs if r.metrics]
    if len(done) > WIDE_TABLE_RUNS:
        from sprayer_drake.sweep_report import HEADLINE
        doc.p(f"{len(done)} finished runs: the headline metrics per run "
              "(every metric of every run is in metrics.csv).")
        doc.table(["run", *HEADLINE], [[r.id] + [fmt(r.metric(m))
                                                 for m in HEADLINE]
                                       for r in done])
    elif done:
        metric_names = sorted({m for r in done for m in r.metrics})
        doc.table(["metric"] + [r.id for r in done],
                  [[m] + [fmt(r.metric(m)) for r in done]
                   for m in metric_names])
    else:
        doc.p("No run finished.")

    # -- runs, times, versions ----------------------------------------------
    replays = [(f"{r.id}: 3-D replay", f"runs/{r.id}/{REPLAY_FILE}")
               for r in runs if (out / "runs" / r.id / REPLAY_FILE).is_file()]
    if replays:
        doc.h(2, "3-D replays")
        doc.p("Self-contained Meshcat pages (open offline in a browser; "
              "drag to orbit, the animation controls are under 'Open "
              "Controls').")
        doc.links(replays)

    doc.h(2, "Runs: times and versions")
    rows = []
    for r in runs:
        info = r.info or r.failure or {}
        simulated = r.scenario.get("duration_s")
        rows.append([
            r.id, r.status, fmt(simulated),
            fmt(info.get("wall_time_s")), fmt(info.get("real_time_factor")),
            fmt(info.get("total_wall_time_s")),
            str(info.get("drake_version", "—")),
            str(info.get("python_version", "—")),
            str(info.get("package_version", "—"))])
    doc.table(["run", "status", "simulated [s]", "wall, simulation [s]",
               "real-time factor", "wall, total [s]", "drake", "python",
               "sprayer_drake"], rows)
    now = versions()
    doc.p(f"Report built with drake {now['drake_version']}, python "
          f"{now['python_version']}, sprayer_drake {now['package_version']} "
          f"on {platform.platform()}.")
    run_versions = {(r.info or r.failure or {}).get("drake_version")
                    for r in runs if (r.info or r.failure)} - {None}
    if len(run_versions) > 1:
        discussion.append("The runs were made with different Drake versions ("
                          + ", ".join(sorted(run_versions)) + "): they are "
                          "not strictly comparable.")

    # -- failures ---------------------------------------------------------
    doc.h(2, "Failed runs")
    failed = [r for r in runs if r.status == "failed"]
    if failed:
        doc.table(["run", "error type", "at t [s]", "error"], [
            [r.id, str(r.failure.get("error_type", "—")),
             fmt(r.failure.get("time_s")), str(r.failure.get("error", "—"))]
            for r in failed])
        discussion.append(
            f"{len(failed)} run(s) failed ({', '.join(r.id for r in failed)})"
            ": every comparison that needs them is incomplete.")
    else:
        doc.p("None.")
    missing = [r for r in runs if r.status == "missing"]
    if missing:
        doc.p("Not run (or interrupted): "
              + ", ".join(r.id for r in missing) + ".")
        discussion.append(f"{len(missing)} run(s) have no result yet ("
                          + ", ".join(r.id for r in missing) + ").")

    short = [r.id for r in runs if r.metrics and r.metrics.get(
        "window_start_s", r.start_s) < r.start_s]
    if short:
        discussion.append("Too short to reach metrics_start_s, measured over "
                          "their last second only: " + ", ".join(short) + ".")

    # -- discussion ---------------------------------------------------------
    doc.h(2, "Discussion")
    summary = []
    if total_sign:
        summary.append(f"{agree_sign} of {total_sign} published baseline → "
                       "variant changes have our sign")
    if total_values:
        summary.append(f"{close_values} of {total_values} published values "
                       f"are within {CLOSE_PCT:g} % of ours")
    if summary:
        doc.p("In numbers: " + "; ".join(summary) + ".")
    else:
        doc.p("The study gives no published values to compare with.")
    if any(r.terrain == "aggressive" for r in runs) and paper:
        discussion.append(
            "The aggressive terrain here is designed after the paper's "
            "figure 7 (its geometry is not published; docs/terrain.md), so "
            "absolute values on it are not expected to match the paper's; "
            "the signs of the changes are the sturdier comparison.")
    doc.items(discussion)

    md_path, html_path = out / "report.md", out / "report.html"
    atomic_write_bytes(md_path, doc.markdown().encode())
    atomic_write_bytes(html_path, doc.html(f"Study {name}").encode())
    return {"markdown": md_path, "html": html_path, "figures": fig_dir}
