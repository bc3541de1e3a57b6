"""Text from a user (a file's name, a maze's label, a setting's name) shown as it is.

The app's titles, captions, errors and warnings are Markdown, and plotly's titles take a little
HTML (``<a href>``, ``<b>``, ``<br>``): a file named ``![p](http://host/pixel.png).txt`` would make
the browser fetch that image and ``[x](http://...)`` would be a link.  :func:`markdown_literal`
makes such text inert for Markdown (every ASCII punctuation character backslash-escaped, which
CommonMark defines as the literal character) and :func:`html_literal` for plotly.  Both first
make control characters visible as ``\\xNN``: a name is shown, never interpreted.
"""

from __future__ import annotations

import html
import re
import string

_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029]")
#: Punctuation that means something inside a line of Markdown (or starts HTML, an entity, maths);
#: the rest (``- . , / ? ; ' " %``) only at the start of a line, where :func:`markdown_literal`
#: escapes whatever comes first.
_INERT = "-.,/?;'\"%"
_PUNCTUATION = re.compile("([" + re.escape("".join(c for c in string.punctuation if c not in _INERT)) + "])")
#: Where GitHub-flavoured Markdown finds a link in plain text (``http://``, ``www.``, ``a@b.c``)
#: and Streamlit a shortcode (``:smile:``): a word joiner (U+2060, invisible) after each of these
#: characters stops both, which backslash escapes do not.
_AUTOLINK = re.compile(r"[:.@]|w(?=ww\\?\.)", re.IGNORECASE)
_LIST_START = re.compile(r"(\d+)\.")


def visible(text: str) -> str:
    """``text`` with control characters (newlines and tabs included) written as ``\\xNN`` / ``\\uNNNN``."""
    return _CONTROL.sub(lambda m: f"\\x{ord(m[0]):02x}" if ord(m[0]) < 0x100 else f"\\u{ord(m[0]):04x}", str(text))


def markdown_literal(text: str) -> str:
    """``text`` for a Markdown element (``st.title``, ``st.caption``, ``st.error``): shown literally.

    ASCII punctuation is backslash-escaped (Markdown, HTML, ``$`` maths; CommonMark reads ``\\x``
    as ``x`` for any punctuation ``x``), and an invisible word joiner follows ``: . @`` and the
    first ``w`` of ``www.``, so that no web address or e-mail becomes a link and no Streamlit
    shortcode (``:smile:``, ``:red[...]``) forms (checked in Chromium)."""
    text = _PUNCTUATION.sub(r"\\\1", visible(text))
    if text and text[0] in _INERT:               # "- x" or "+ x" would start a list
        text = "\\" + text
    text = _LIST_START.sub(r"\1\\.", text, count=1) if _LIST_START.match(text) else text   # "1. x" too
    return _AUTOLINK.sub("\\g<0>\u2060", text)


def html_literal(text: str) -> str:
    """``text`` for a plotly title or label (a subset of HTML): shown literally."""
    return html.escape(visible(text), quote=False)
