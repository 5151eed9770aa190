"""Text that goes into a one-line message (control characters escaped, long values cut), onto the terminal, or into a
CSV cell (no spreadsheet formula)."""
from __future__ import annotations

import re

_ESCAPES = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def one_line(value: object, *, limit: int = 200) -> str:
    """``value`` as printable single-line text: control characters (C0, DEL, C1) escaped, at most ``limit`` chars.

    Use it for anything read from a user's file that goes into an error or warning (a layer name, an attribute
    value, a raw DXF line), so that terminal escape sequences never reach the terminal and a message stays one line.

    Examples
    --------
    >>> one_line("SHELF\\x1b[31m\\nX")
    'SHELF\\\\x1b[31m\\\\nX'
    >>> one_line("a" * 10, limit=4)
    'aaa…'
    """
    text = value.decode("utf-8", "replace") if isinstance(value, (bytes, bytearray)) else str(value)
    out = []
    for ch in text:
        code = ord(ch)
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif code < 0x20 or code == 0x7F or 0x80 <= code < 0xA0:
            out.append(f"\\x{code:02x}")
        else:
            out.append(ch)
    result = "".join(out)
    return result if len(result) <= limit else result[: max(limit - 1, 0)] + "…"


_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def csv_safe(cell: object) -> str:
    """A CSV text cell that a spreadsheet cannot run as a formula (OWASP "CSV injection"): a cell starting with
    ``=``, ``+``, ``-``, ``@``, tab or carriage return gets a leading ``'``, unless it is a plain number (``-1.5``
    stays a number).

    Examples
    --------
    >>> csv_safe("=HYPERLINK(\\"http://x\\")"), csv_safe("-2.5e-3"), csv_safe("-1+2"), csv_safe("P-001")
    ('\\'=HYPERLINK("http://x")', '-2.5e-3', "'-1+2", 'P-001')
    """
    text = str(cell)
    if text.startswith(_FORMULA_START) and not _NUMBER.fullmatch(text):
        return "'" + text
    return text


#: every C0 control but newline and tab, DEL and the C1 controls -> a visible escape (``\x1b``, ``\r``)
_TERMINAL_TABLE = {code: ("\\r" if code == 0x0D else f"\\x{code:02x}")
                   for code in (*range(0x20), 0x7F, *range(0x80, 0xA0)) if code not in (0x0A, 0x09)}


def terminal_safe(text: str) -> str:
    """``text`` with every control character but newline and tab shown as an escape, so that a name from a
    drawing (``ESC ]52;`` writes the clipboard, ``ESC [2J`` clears the screen) cannot drive the terminal. Valid JSON
    passes unchanged (it has no raw control characters but whitespace).

    Examples
    --------
    >>> terminal_safe("SHELF\\x1b]52;c;ZWNobw==\\x07\\n")
    'SHELF\\\\x1b]52;c;ZWNobw==\\\\x07\\n'
    """
    return text.translate(_TERMINAL_TABLE)
