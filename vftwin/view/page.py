"""One self-contained HTML page: plotly.js inlined once, figures as JSON, no network needed.

Figures are drawn by `Plotly.newPlot` from their JSON when the page loads, or, for the ones in a
closed `<details>` (the plans of a campaign page), when it is first opened. Errors thrown by
scripts are kept in `window.vftwinErrors` (the browser tests read it).

Every text reaches the page through `vftwin.view.markup` (escaped by construction): the body
must be `markup.Html`, the figures' JSON is made safe for its `<script>` element there.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vftwin import palette
from vftwin.storage import atomic_write_text
from vftwin.view.markup import Html, html, join, script_json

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


def legend_html(items: list[str]) -> Html:
    """Swatches for the named palette entries (keys of `palette.LEGEND`)."""
    spans = [html('<span><i class="sw" style="background:{}"></i>{}</span>', palette.LEGEND[k], k)
             for k in items]
    return html('<div class="legend">{}</div>', join(spans))


def table_html(header: Sequence[Any], rows: Sequence[Sequence[Any]]) -> Html:
    """An HTML table; every cell is escaped unless it is `Html` (markup made by markup.html)."""
    head = join(html("<th>{}</th>", h) for h in header)
    body = join(html("<tr>{}</tr>", join(html("<td>{}</td>", c) for c in r)) for r in rows)
    return html("<table><thead><tr>{}</tr></thead><tbody>{}</tbody></table>", head, body)


def plotly_js() -> str:
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def render(title: str, body: Html, figures: dict[str, dict[str, Any]]) -> str:
    """The whole page. `figures` maps a div id in `body` to a plotly figure dict; `body` is
    markup.Html (a plain str is refused: it may hold data that was never escaped)."""
    if not isinstance(body, Html):
        raise TypeError("the page body must be markup.Html (build it with vftwin.view.markup)")
    page = html(
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        "<title>{title}</title><style>{style}</style><script>{boot}</script>"
        "<script>{plotly}</script></head><body>\n{body}\n"
        '<script type="application/json" id="vftwin-figures">{data}</script>'
        "<script>{draw}</script></body></html>\n",
        title=title, style=Html(STYLE), boot=Html(BOOT), plotly=Html(plotly_js()), body=body,
        data=script_json(figures), draw=Html(DRAW))
    return str(page)


def write(path: Path, title: str, body: Html, figures: dict[str, dict[str, Any]]) -> Path:
    atomic_write_text(path, render(title, body, figures))
    return path
