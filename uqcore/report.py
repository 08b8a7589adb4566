"""A run's report as one self-contained HTML page: ``report.html`` in the run directory.

The page holds the study, the results table, every figure and the reproduction notes.
It needs nothing else to open: the figures are inlined as ``data:`` URIs, the style sheet
is inline, and there is no script and no link to any other site, so it reads the same
offline, attached to a mail or archived beside the results. Every string taken from
``results.json`` is HTML-escaped.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from uqcore.study.naming import case_label, path_under
from uqcore.study.results import method_timings

REPORT_NAME = "report.html"

_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 75em;
       padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.92em; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.6em; text-align: right; }
th { background: #f3f3f3; }
td.name, th.name { text-align: left; }
caption { text-align: left; font-weight: 600; padding: 0.3em 0; }
figure { margin: 1em 0 2em; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.9em; }
pre { background: #f7f7f7; padding: 0.8em; overflow-x: auto; font-size: 0.88em; }
.note { color: #555; font-size: 0.9em; }
.warning { color: #8a4b00; }
"""


def _e(value: Any) -> str:
    return html.escape(str(value), quote=True)


def _num(value: Any, spec: str = ".4g") -> str:
    if value is None:
        return "&ndash;"
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return format(value, spec)
    return _e(value)


def _plain(value: Any) -> str:
    """A number as ``%g`` (``3.3e+09``), anything else as it is."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return format(value, "g")
    return str(value)


def _unit(units: Mapping[str, str], name: str) -> str:
    unit = units.get(name, "")
    return "" if unit in ("", "1") else f" {unit}"


def _study_section(results: Mapping[str, Any], units: Mapping[str, str]) -> list[str]:
    study = results.get("study") or {}
    model = study.get("model") or {}
    out = ["<h2>Study</h2>", "<table>"]
    rows = [("model", model.get("name", (results.get("model") or {}).get("name", "")))]
    options = model.get("options") or {}
    if options:
        rows.append(("model options", ", ".join(f"{k} = {v}" for k, v in options.items())))
    fixed = study.get("fixed") or {}
    if fixed:
        rows.append(("fixed / swept", ", ".join(f"{k} = {v}" for k, v in fixed.items())))
    design = study.get("design") or {}
    if design:
        rows.append(
            ("training design", ", ".join(f"{k} = {v}" for k, v in design.items() if k != "params"))
        )
    surrogates = study.get("surrogate") or []
    if surrogates:
        rows.append(
            ("methods", ", ".join(str(s.get("label") or s.get("name")) for s in surrogates))
        )
    mc = study.get("monte_carlo") or {}
    if mc:
        rows.append(("Monte Carlo", ", ".join(f"{k} = {v}" for k, v in mc.items())))
    for key, value in rows:
        out.append(f'<tr><th class="name">{_e(key)}</th><td class="name">{_e(value)}</td></tr>')
    out.append("</table>")
    params = results.get("random") or []
    if params:
        out.append("<table><caption>Random inputs</caption>")
        out.append('<tr><th class="name">input</th><th class="name">distribution</th></tr>')
        for p in params:
            args = ", ".join(
                f"{k} = {_plain(v)}{_unit(units, p['name'])}"
                for k, v in p.items()
                if k not in ("name", "distribution")
            )
            out.append(
                f'<tr><td class="name">{_e(p["name"])}</td>'
                f'<td class="name">{_e(p.get("distribution", ""))}: {_e(args)}</td></tr>'
            )
        out.append("</table>")
    return out


def _results_section(results: Mapping[str, Any], units: Mapping[str, str]) -> list[str]:
    out = [
        "<h2>Results</h2>",
        '<p class="note">mean and std: of each method\'s Monte Carlo sample; P(&gt; level): '
        "exceedance probability with its "
        f"{_e(results.get('exceedance_ci_method', ''))} confidence interval; KS: "
        "Kolmogorov&ndash;Smirnov distance to the full-model sample; runs: full-model "
        "evaluations the method needed; seconds: its compute time (model runs, fit and "
        "prediction).</p>",
    ]
    for case in results["cases"]:
        label = case_label(case.get("swept") or {}) or "single case"
        for output in case.get("outputs", results.get("outputs") or []):
            levels: list[str] = []
            for entry in case["methods"].values():
                for lv in (entry.get("stats") or {}).get(output, {}).get("exceedance", {}):
                    if lv not in levels:
                        levels.append(lv)
            out.append(
                f"<table><caption>{_e(output)}{_e(_unit(units, output))} &mdash; "
                f"{_e(label)}</caption>"
            )
            head = ['<th class="name">method</th>', "<th>mean</th>", "<th>std</th>"]
            head += [f"<th>P(&gt; {_e(lv)})</th>" for lv in levels]
            head += ["<th>KS</th>", "<th>runs</th>", "<th>seconds</th>"]
            out.append("<tr>" + "".join(head) + "</tr>")
            for method, entry in case["methods"].items():
                st = (entry.get("stats") or {}).get(output)
                cells = [f'<td class="name">{_e(method)}</td>']
                if not st:
                    cells.append(f'<td colspan="{4 + len(levels)}" class="name">not fitted</td>')
                else:
                    cells += [f"<td>{_num(st.get('mean'))}</td>", f"<td>{_num(st.get('std'))}</td>"]
                    for lv in levels:
                        p = st.get("exceedance", {}).get(lv)
                        ci = st.get("exceedance_ci", {}).get(lv) or [None, None]
                        cells.append(
                            f"<td>{_num(p, '.3f')} [{_num(ci[0], '.3f')}, {_num(ci[1], '.3f')}]</td>"
                        )
                    cells.append(f"<td>{_num(st.get('ks_distance'), '.3f')}</td>")
                cells.append(f"<td>{_num(entry.get('n_model_evaluations'), 'd')}</td>")
                seconds = method_timings(results, case["index"], method).get("seconds")
                cells.append(f"<td>{_num(seconds, '.3g')}</td>")
                out.append("<tr>" + "".join(cells) + "</tr>")
            out.append("</table>")
        for w in case.get("warnings") or []:
            out.append(f'<p class="warning">warning ({_e(label)}): {_e(w)}</p>')
    return out


def _figures_section(figures: Sequence[Path]) -> list[str]:
    out = ["<h2>Figures</h2>"]
    for path in figures:
        data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
        name = _e(Path(path).name)
        out.append(
            f'<figure><img src="data:image/png;base64,{data}" alt="{name}">'
            f"<figcaption>{name}</figcaption></figure>"
        )
    return out


def _reproduction_section(results: Mapping[str, Any], out_dir: Path) -> list[str]:
    run = results.get("run") or {}
    wall = (results.get("timings") or {}).get("wall")
    name = out_dir.name or "DIR"
    out = [
        "<h2>Reproduction</h2>",
        "<ul>",
        f"<li>uqcore {_e(results.get('uqcore_version', '?'))}, study hash "
        f"<code>{_e(results.get('study_hash', '?'))}</code>, model cache key "
        f"<code>{_e((results.get('model') or {}).get('cache_key', '?'))}</code></li>",
        f"<li>run: {_e(', '.join(f'{k} = {v}' for k, v in run.items()))}"
        + (f"; {wall:.1f} s wall time" if isinstance(wall, (int, float)) else "")
        + "</li>",
        f"<li>rerun: <code>uq run {_e(name)}/study.toml --out NEW_DIR</code> gives the same "
        "numbers (timings aside) on any executor and batch size; "
        f"<code>uq report {_e(name)} --html</code> redraws this page from results.json</li>",
        "</ul>",
    ]
    study_toml = path_under(out_dir, "study.toml")
    if study_toml.is_file():
        out.append("<p>The study as run (<code>study.toml</code>):</p>")
        text = study_toml.read_bytes().decode("utf-8", errors="replace")  # shown, not parsed
        out.append(f"<pre>{_e(text)}</pre>")
    return out


def report_html(
    results: Mapping[str, Any],
    out_dir: str | Path,
    figures: Sequence[Path],
    units: Mapping[str, str] | None = None,
) -> str:
    """The page's HTML text: study, results table, every figure, reproduction notes."""
    out = Path(out_dir)
    units = units or {}
    study = (results.get("study") or {}).get("study") or {}
    title = study.get("name") or (results.get("model") or {}).get("name") or "uq study"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(title)} &mdash; uqcore report</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>{_e(title)}</h1>",
    ]
    if study.get("description"):
        parts.append(f"<p>{_e(study['description'])}</p>")
    parts += _study_section(results, units)
    parts += _results_section(results, units)
    parts += _figures_section(figures)
    parts += _reproduction_section(results, out)
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_report(
    results: Mapping[str, Any],
    out_dir: str | Path,
    figures: Sequence[Path],
    units: Mapping[str, str] | None = None,
) -> Path:
    """Write ``report.html`` into ``out_dir``; returns its path."""
    path = path_under(out_dir, REPORT_NAME)
    path.write_text(report_html(results, out_dir, figures, units), encoding="utf-8")
    return path
