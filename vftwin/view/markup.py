"""The one way text reaches a view's HTML: escaped by construction.

`Html` is a `str` that is markup already. Only this module makes one, and only from a trusted
template (a literal in the code) whose every argument is escaped, or from parts each escaped
unless it is `Html` itself. Whatever the data holds (a task name, a campaign folder's name, a
drop reason, a value of summary.json) is therefore text on the page, never markup:

    html("<p>{} trials, seed {}</p>", st.trials, st.seed)   # both arguments escaped
    join(html("<li>{}</li>", e) for e in events)             # Html parts kept, str escaped

`page.render` takes the body only as `Html`, so a page builder that pastes a string in
fails loudly instead of writing it raw. JSON for a `<script>` element goes through
`script_json`: `<`, `>`, `&`, U+2028 and U+2029 become `\\uXXXX` escapes, so no value in it can
close the element (`</script>`) or open a comment.

Plotly draws its own text (titles, captions, hover labels) from a small HTML-like markup of
its own; the data put into such text goes through `escape` too (plotly shows `&lt;` as `<`).
"""

from __future__ import annotations

import html as _stdlib_html
import json
import string
from collections.abc import Iterable
from typing import Any


class Html(str):
    """Text that is HTML already (made by this module, never from data directly)."""

    __slots__ = ()

    def __add__(self, other: str) -> Html:  # Html + Html stays Html; Html + str escapes
        return Html(str.__add__(self, escape(other)))

    def __radd__(self, other: str) -> Html:
        return Html(str.__add__(escape(other), self))


def escape(value: Any) -> Html:
    """`value` as text in HTML (an `Html` value is kept as it is)."""
    if isinstance(value, Html):
        return value
    return Html(_stdlib_html.escape(str(value), quote=True))


class _EscapingFormatter(string.Formatter):
    """str.format with every replacement field escaped after formatting (unless Html)."""

    def format_field(self, value: Any, format_spec: str) -> str:
        if isinstance(value, Html) and not format_spec:
            return value
        return _stdlib_html.escape(format(value, format_spec), quote=True)

    def convert_field(self, value: Any, conversion: str | None) -> Any:
        # `!r` / `!s` give a plain str, which format_field then escapes
        return value if conversion is None else super().convert_field(value, conversion)


_FORMATTER = _EscapingFormatter()


def html(template: str, /, *args: Any, **kwargs: Any) -> Html:
    """The trusted `template` (a literal of the code, `str.format` syntax) with every argument
    escaped: `html('<a href="#{}">{}</a>', anchor, name)`."""
    return Html(_FORMATTER.vformat(template, args, kwargs))


def join(parts: Iterable[Any], sep: str = "") -> Html:
    """The parts one after the other, each escaped unless it is Html (`sep` is trusted)."""
    return Html(sep.join(escape(p) for p in parts))


_SCRIPT_UNSAFE = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026",
                  "\u2028": "\\u2028", "\u2029": "\\u2029"}


def script_json(obj: Any) -> Html:
    """JSON to place inside `<script type="application/json">` (read with JSON.parse): the
    characters that could end the element or the script are `\\uXXXX` escapes (they occur only
    inside JSON strings, where such an escape means the same character)."""
    text = json.dumps(obj, separators=(",", ":"), allow_nan=False)
    return Html(text.translate(str.maketrans(_SCRIPT_UNSAFE)))
