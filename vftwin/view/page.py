"""One self-contained HTML page: plotly.js inlined once, figures as JSON, no network needed.

Figures are drawn by `Plotly.newPlot` from their JSON when the page loads, or, for the ones in a
closed `<details>` (the plans of a campaign page), when it is first opened. Errors thrown by
scripts are kept in `window.vftwinErrors` (the browser tests read it).
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

from vftwin import palette
from vftwin.storage import atomic_write_text

STYLE = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:1.2em;color:#222}
h1{font-size:1.35em;margin:.2em 0} h2{font-size:1.1em;margin:1.2em 0 .4em}
.legend span{display:inline-block;margin-right:1.1em;white-space:nowrap}
.sw{display:inline-block;width:1.6em;height:.9em;vertical-align:middle;margin-right:.35em;
 border:1px solid #555}
table{border-collapse:collapse;font-size:.86em;margin:.4em 0}
td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left;vertical-align:top}
th{background:#f2f2f2} .bad{color:DROPPED;font-weight:bold} .note{color:#555;font-size:.9em}
.verdict{font-weight:bold;padding:0 .4em;border-radius:.3em;color:#fff}
details{margin:.5em 0} summary{cursor:pointer;font-weight:bold}
.fig{width:100%;max-width:1100px;height:640px}
""".replace("DROPPED", palette.DROPPED)

BOOT = """
window.vftwinErrors = [];
window.addEventListener('error', function (e) { window.vftwinErrors.push(String(e.message)); });
"""

DRAW = """
(function () {
  var figs = JSON.parse(document.getElementById('vftwin-figures').textContent);
  window.vftwinFigures = figs;
  function draw(id) {
    var el = document.getElementById(id);
    if (!el || el.dataset.drawn) return;
    el.dataset.drawn = '1';
    var f = figs[id];
    Plotly.newPlot(el, f.data, f.layout, {responsive: true, displaylogo: false})
      .then(function () { if (f.frames && f.frames.length) return Plotly.addFrames(el, f.frames); })
      .then(function () { el.dataset.ready = '1'; })
      .catch(function (e) { window.vftwinErrors.push(String(e)); });
  }
  window.vftwinDraw = draw;
  Object.keys(figs).forEach(function (id) {
    var el = document.getElementById(id);
    var d = el && el.closest('details');
    if (d && !d.open) d.addEventListener('toggle', function () { if (d.open) draw(id); });
    else draw(id);
  });
  function openHash() {
    var d = location.hash && document.getElementById(location.hash.slice(1));
    if (d && d.tagName === 'DETAILS') d.open = true;
  }
  window.addEventListener('hashchange', openHash);
  openHash();
})();
"""


def esc(s: Any) -> str:
    return html.escape(str(s), quote=True)


def legend_html(items: list[str]) -> str:
    """Swatches for the named palette entries (keys of `palette.LEGEND`)."""
    spans = [f'<span><i class="sw" style="background:{palette.LEGEND[k]}"></i>{esc(k)}</span>'
             for k in items]
    return '<div class="legend">' + "".join(spans) + "</div>"


def table_html(header: list[str], rows: list[list[str]], raw: bool = False) -> str:
    """An HTML table; cells are escaped unless `raw` (then they are trusted HTML)."""
    head = "".join(f"<th>{esc(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c if raw else esc(c)}</td>" for c in r) + "</tr>"
                   for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def plotly_js() -> str:
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def render(title: str, body: str, figures: dict[str, dict[str, Any]]) -> str:
    """The whole page. `figures` maps a div id in `body` to a plotly figure dict."""
    data = json.dumps(figures, separators=(",", ":"), allow_nan=False)
    data = data.replace("</", "<\\/")  # nothing in the JSON can close the script element
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{esc(title)}</title><style>{STYLE}</style><script>{BOOT}</script>"
        f"<script>{plotly_js()}</script></head><body>\n{body}\n"
        f'<script type="application/json" id="vftwin-figures">{data}</script>'
        f"<script>{DRAW}</script></body></html>\n"
    )


def write(path: Path, title: str, body: str, figures: dict[str, dict[str, Any]]) -> Path:
    atomic_write_text(path, render(title, body, figures))
    return path
