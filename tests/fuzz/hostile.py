"""Hostile inputs of issue 13 item 1, as generators (shared by the tests and
``benchmarks/bench_io.py --hostile``).

* :func:`use_doubling` - a chain of ``<use>`` each drawing the previous group twice:
  ``levels`` = 12 gives 4096 identical lines from ~800 bytes.
* :func:`use_nested` - the same chain ``depth`` deep (30: 2^30 lines from ~2 KB).
* :func:`star` - ``n`` lines through one point (their crossings all coincide up to
  round-off).
"""

from __future__ import annotations

import math


def use_doubling(levels: int = 12) -> bytes:
    """``2**levels`` identical red lines in a black square, through ``<use>`` doubling."""
    parts = [
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
        'viewBox="0 0 10 10"><rect x="0" y="0" width="10" height="10" stroke="#000"/>'
        '<defs><g id="g0"><line x1="0" y1="0" x2="10" y2="10" stroke="#f00"/></g>'
    ]
    for k in range(1, levels + 1):
        parts.append(f'<g id="g{k}"><use xlink:href="#g{k - 1}"/><use xlink:href="#g{k - 1}"/></g>')
    parts.append(f'</defs><use xlink:href="#g{levels}"/></svg>')
    return "".join(parts).encode()


def use_nested(depth: int = 30) -> bytes:
    """The doubling chain ``depth`` deep (``2**depth`` lines once expanded)."""
    return use_doubling(depth)


def star(n: int = 500) -> bytes:
    """``n`` red lines through the centre of a black square."""
    parts = [
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="-1 -1 2 2">'
        '<rect x="-1" y="-1" width="2" height="2" stroke="#000"/>'
    ]
    for k in range(n):
        a = math.pi * k / n
        c, s = math.cos(a), math.sin(a)
        parts.append(
            f'<line x1="{-c:.12g}" y1="{-s:.12g}" x2="{c:.12g}" y2="{s:.12g}" stroke="#f00"/>'
        )
    parts.append("</svg>")
    return "".join(parts).encode()
