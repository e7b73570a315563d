"""Ctrl-C and SIGTERM, made reliable.

Python turns SIGINT into a KeyboardInterrupt wherever the main thread happens to be; raised
inside a finaliser or weakref callback it is printed and ignored. So the handler also sets
a flag that the result loops check after every result: an interrupt is never lost.
"""

from __future__ import annotations

import signal

_requested = False


def _handler(signum, frame):
    global _requested
    _requested = True
    raise KeyboardInterrupt


def install() -> None:
    """Route SIGINT and SIGTERM through the handler (the CLI does this once)."""
    signal.signal(signal.SIGINT, _handler)
    signal.signal(signal.SIGTERM, _handler)


def check() -> None:
    """Raise KeyboardInterrupt if an interrupt arrived (even one Python swallowed)."""
    if _requested:
        raise KeyboardInterrupt
