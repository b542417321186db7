"""Driving the viewer from a headless Chromium (for the browser tests and ``tamp bench
viewer``): Debian's ``chromium`` through playwright, never a downloaded browser.

:func:`open_browser` starts Chromium with a throw-away profile (a context manager yielding a
playwright page); :func:`wait_for_client` waits until the page's websocket is connected to the
viewer; :func:`sync` returns once the browser has applied every message the server sent
before the call (a render request is answered in order, after them).
"""

from __future__ import annotations

import contextlib
import shutil
import tempfile
import time
from collections.abc import Iterator
from typing import Any

from tamp.errors import InputError

__all__ = ["CHROMIUM_ARGS", "VIEWPORT", "chromium_path", "open_browser", "sync", "wait_for_client"]

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
#: the window size (pixels)
VIEWPORT = {"width": 1280, "height": 800}


def chromium_path() -> str | None:
    """The ``chromium`` executable on PATH, or None."""
    return shutil.which("chromium")


@contextlib.contextmanager
def open_browser(*, viewport: dict[str, int] | None = None) -> Iterator[Any]:
    """A new page of a headless Chromium (closed on exit). InputError when Chromium or
    playwright is missing."""
    executable = chromium_path()
    if executable is None:
        raise InputError("Chromium is not installed (no `chromium` on PATH)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise InputError("playwright is not installed (pip install playwright)") from None
    with sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
        context = p.chromium.launch_persistent_context(
            profile,
            executable_path=executable,
            args=CHROMIUM_ARGS,
            headless=True,
            viewport=viewport or VIEWPORT,
        )
        try:
            yield context.new_page()
        finally:
            context.close()


def wait_for_client(viewer: Any, timeout: float = 30.0, *, known: set[int] | None = None) -> Any:
    """The first client connected to ``viewer``'s server that is not in ``known`` (ids);
    AssertionError after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for cid, client in viewer.server.get_clients().items():
            if known is None or cid not in known:
                return client
        time.sleep(0.02)
    raise AssertionError(f"no browser connected to {viewer.url} within {timeout} s")


def sync(client: Any, timeout: float = 60.0) -> None:
    """Return once the browser of ``client`` has applied every earlier message: viser answers
    a render request after the messages queued before it."""
    client.get_render(32, 32, timeout=timeout)
