"""Whatever a campaign folder holds reaches the view's HTML as text, never as markup: script
payloads in summary.json, trials.jsonl and the folder's own name appear only escaped, the
figures' JSON cannot close its <script> element, and malformed files are one error line."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest

from vftwin.view import markup, page

IMG = "<img src=x onerror=\"window.pwned=1;document.title='pwned'\">"
CLOSE = "</script><script>window.pwned=2;document.title='pwned'</script>"
SVG = "\"'><svg onload=window.pwned=3>"
SEPARATORS = "\u2028\u2029<!--"
PAYLOADS = (IMG, CLOSE, SVG)
TASK = "square_prism/1"
ALLOWED_TAGS = {"html", "head", "meta", "title", "style", "script", "body", "h1", "h2", "p",
                "code", "div", "table", "thead", "tbody", "tr", "th", "td", "a", "span", "i",
                "details", "summary"}


class Tags(HTMLParser):
    """Every start tag with its attributes, the text, and what each <script> holds."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.text: list[str] = []
        self.scripts: list[str] = []
        self._in_script = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        if tag == "script":
            self._in_script = True
            self.scripts.append("")

    def handle_endtag(self, tag: str) -> None:
        if tag == "script":
            self._in_script = False

    def handle_data(self, data: str) -> None:
        if self._in_script:
            self.scripts[-1] += data
        else:
            self.text.append(data)


def parsed(html: str) -> Tags:
    t = Tags()
    t.feed(html)
    t.close()
    return t


def assert_no_markup_from_data(html: str) -> Tags:
    t = parsed(html)
    names = {n for n, _ in t.tags}
    assert names <= ALLOWED_TAGS, names - ALLOWED_TAGS
    handlers = [(n, a) for n, a in t.tags for k in a if k.startswith("on")]
    assert handlers == [], handlers
    assert len(t.scripts) == 4  # boot, plotly.js, the figures' JSON, the drawing script
    for s in (t.scripts[0], t.scripts[3]):
        assert "pwned" not in s
    for raw in PAYLOADS:
        assert raw not in html  # only ever escaped
    return t


def write_campaign(root: Path, summary_changes: dict[str, Any] | None = None,
                   trial_lines: list[str] | None = None) -> Path:
    """A campaign folder written by hand: summary.json, trials.jsonl, campaign.json, one plan;
    every free-text field holds a script payload."""
    from tests.twin.handplans import make_plan
    from vftwin.campaign.store import plan_file_name

    root.mkdir(parents=True)
    settings = {"tasks": [TASK], "trials": 2, "seed": 0, "arm": "floating", "planner": {},
                "noise": {"schema": "vftwin-noise/1", "name": "n", "params": {}}}
    (root / "campaign.json").write_text(json.dumps({"schema": "vftwin-campaign/1",
                                                     **settings}))
    summary = {
        "schema": "vftwin-campaign-summary/1",
        "settings": {**settings, "noise": {"name": IMG + CLOSE + SEPARATORS}},
        "tasks": [{"task": TASK, "verdict": IMG, "failures": 1, "completed": 2,
                   "failure_rate": 0.5, "failure_ci95": [0.1, 0.9],
                   "overlap": {"left": {"mean": 0.8, "std": 0.1},
                               "right": {"mean": 0.7, "std": 0.0}},
                   "plan_status": CLOSE, "error_messages": [SVG]}],
    }
    summary.update(summary_changes or {})
    (root / "summary.json").write_text(json.dumps(summary))
    recs = [{"schema": "vftwin-campaign-trial/1", "task": TASK, "trial": i, "seed": i,
             "status": "ok", "dropped": i == 1, "overlap": {"left": 0.8, "right": 0.7},
             "drop_reason": IMG if i == 1 else None, "noise": CLOSE, "error": None}
            for i in range(2)]
    lines = trial_lines if trial_lines is not None else [json.dumps(r) for r in recs]
    (root / "trials.jsonl").write_text("".join(x + "\n" for x in lines))
    plan = make_plan("square_prism", "1", ["slide_left_up", "move_up"])
    (root / "plans").mkdir()
    (root / "plans" / plan_file_name(TASK)).write_text(json.dumps(plan))
    return root


def view(target: Path, out: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    from vftwin.cli.main import main

    capsys.readouterr()
    code = main(["view", str(target), "-o", str(out)])
    return code, capsys.readouterr().err


@pytest.fixture
def campaign_html(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> Path:
    root = write_campaign(tmp_path / ("camp" + IMG.replace("/", "")))
    out = tmp_path / "view.html"
    code, err = view(root, out, capsys)
    assert code == 0, err
    return out


def test_campaign_payloads_reach_the_page_only_escaped(campaign_html: Path) -> None:
    html = campaign_html.read_text()
    t = assert_no_markup_from_data(html)
    text = "".join(t.text)
    assert IMG in text and CLOSE in text  # shown to the reader, as text
    assert "&lt;img src=x onerror=" in html
    assert "\u2028" not in t.scripts[2] and "\u2029" not in t.scripts[2]
    figs = json.loads(t.scripts[2])
    assert set(figs) >= {"fig-failure", "fig-overlap", "fig-plan-0"}


def test_figure_json_cannot_leave_its_script_element() -> None:
    fig = {"data": [{"type": "bar", "x": [CLOSE], "y": [1], "text": [SEPARATORS + "&amp;"]}],
           "layout": {"title": {"text": CLOSE + IMG}}}
    html = page.render("t " + CLOSE, markup.html("<p>{}</p>", IMG), {"fig": fig})
    t = assert_no_markup_from_data(html)
    assert json.loads(t.scripts[2]) == {"fig": fig}  # the same data, read back by JSON.parse
    assert "</script" not in t.scripts[2] and "<!--" not in t.scripts[2]
    assert "\u2028" not in t.scripts[2] and "\u2029" not in t.scripts[2]


def test_markup_escapes_by_construction() -> None:
    h = markup.html('<a href="#{}">{:.1f} {}</a>', '"><b>', 2.25, markup.html("<b>{}</b>", "<"))
    assert h == '<a href="#&quot;&gt;&lt;b&gt;">2.2 <b>&lt;</b></a>'
    assert isinstance(h, markup.Html)
    assert markup.join(["<i>", markup.Html("<br>")]) == "&lt;i&gt;<br>"
    assert markup.Html("<p>") + "<x>" == "<p>&lt;x&gt;"  # plain text added to Html: escaped
    assert "<x>" + markup.Html("<p>") == "&lt;x&gt;<p>"
    with pytest.raises(TypeError, match="markup.Html"):
        page.render("t", "<p>raw</p>", {})  # type: ignore[arg-type]


def test_a_payload_in_a_number_field_is_one_error_line(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    root = write_campaign(tmp_path / "c", {"settings": {"trials": IMG}})
    out = tmp_path / "v.html"
    code, err = view(root, out, capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert str(root / "summary.json") in lines[0] and "settings.trials" in lines[0], err
    assert "internal" not in err and not out.exists()


@pytest.mark.parametrize("line, words", [
    ("[1,2]", "line 1: expected a trial record"),
    (json.dumps({"schema": "vftwin-campaign-trial/1", "task": TASK, "trial": 99,
                 "status": "ok"}), "line 1: trial: 99 is past the campaign's 2 trials"),
    (json.dumps({"schema": "vftwin-campaign-trial/1", "task": TASK, "trial": 0,
                 "status": IMG}), "line 1: status"),
])
def test_a_malformed_trials_file_is_one_error_line(tmp_path: Path, line: str, words: str,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    root = write_campaign(tmp_path / "c", trial_lines=[line])
    out = tmp_path / "v.html"
    code, err = view(root, out, capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert str(root / "trials.jsonl") in lines[0] and words in lines[0], err
    assert not out.exists()


def test_malformed_summary_and_trial_files_name_the_file(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    root = write_campaign(tmp_path / "c", {"tasks": [{"task": TASK, "failures": "many"}]})
    code, err = view(root, tmp_path / "v.html", capsys)
    assert code == 2 and "summary.json: tasks.0.failures: expected an integer" in err, err
    from tests.twin.handplans import make_plan

    trial = tmp_path / "t" / "trial.json"
    trial.parent.mkdir()
    plan = make_plan("square_prism", "1", ["slide_left_up"])
    (trial.parent / "plan.json").write_text(json.dumps(plan))
    trial.write_text(json.dumps({"schema": "vftwin-trial/1", "task": TASK, "object": 5}))
    code, err = view(trial, tmp_path / "t.html", capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert f"{trial}: cannot draw this trial: not a valid vftwin-trial/1 file" in err, err


def test_no_payload_runs_in_the_browser(campaign_html: Path) -> None:
    from .conftest import chrome
    from .test_browser import js_errors, open_page, wait_for

    d = chrome()
    try:
        open_page(d, campaign_html, "fig-failure")
        d.execute_script("document.getElementById('plan-0').open = true;")
        wait_for(d, "var e=document.getElementById('fig-plan-0');return e&&e.dataset.ready",
                 "the plan's figure")
        assert d.execute_script("return typeof window.pwned") == "undefined"
        assert d.title == "vftwin view: campaign camp" + IMG.replace("/", "")  # text, unchanged
        assert d.execute_script("return document.querySelectorAll('img, svg[onload]').length") \
            == 0
        assert IMG in d.find_element("tag name", "body").text  # shown as text
        assert js_errors(d) == []
    finally:
        d.quit()
