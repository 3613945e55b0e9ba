"""A headless Chromium for the viewer's tests, benchmark and the demo's screenshot: the system
browser (Debian's `chromium`), driven by Playwright (which then needs no browser download).

The flags keep a headless browser quiet on a closed network (no background networking,
component updates, sync or QUIC) and give WebGL without a GPU (SwiftShader).
"""
from __future__ import annotations

import os
import tempfile
import asyncio
import threading
import contextlib
import shutil
from pathlib import Path

CHROMIUM_FLAGS = ("--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--enable-unsafe-swiftshader")
VIEWPORT = {"width": 1000, "height": 800}


def find_chromium() -> str | None:
    """The Chromium executable ($GAITFIT_CHROMIUM, else chromium / chromium-browser on PATH), or None."""
    env = os.environ.get("GAITFIT_CHROMIUM")
    if env:
        return env if os.path.exists(env) else None
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def unavailable_reason() -> str | None:
    """Why no browser can be driven here (None when one can)."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "Python playwright is not installed (pip install playwright; the system Chromium is used)"
    if find_chromium() is None:
        return "no Chromium found (apt-get install chromium, or set GAITFIT_CHROMIUM)"
    return None


@contextlib.contextmanager
def chromium(extra_flags=()):
    """A fresh headless Chromium (own profile folder) as a Playwright BrowserContext.

    bypass_csp lets Playwright evaluate its own string predicates in the page, which the
    viewer's Content-Security-Policy (no eval) would otherwise refuse."""
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="gaitfit-chromium-") as profile, sync_playwright() as p:
        ctx = launch(p, profile, extra_flags)
        ctx.playwright = p
        try:
            yield ctx
        finally:
            ctx.close()


def launch(playwright, profile_dir, extra_flags=()):
    """The system Chromium with its own profile folder (a fresh --user-data-dir)."""
    return playwright.chromium.launch_persistent_context(str(profile_dir), executable_path=find_chromium(), headless=True,
                                                         args=[*CHROMIUM_FLAGS, *extra_flags], viewport=VIEWPORT,
                                                         bypass_csp=True)


def wait_ready(page, timeout_s: float = 20.0) -> None:
    """Until the page has drawn what it was asked for (a frozen time: every keyframe for it)."""
    page.wait_for_function("window.gaitfit && window.gaitfit.ready === true", timeout=timeout_s * 1000)


def screenshot_viewer(url: str, out_png, *, freeze_s: float | None = None, renderer: str | None = None,
                      element: str = "body") -> Path:
    """One picture of the viewer at url (frozen at source time freeze_s when given), written
    to a temporary file beside out_png and then renamed."""
    out_png = Path(out_png)
    params = [f"t={freeze_s}"] if freeze_s is not None else []
    params += [f"renderer={renderer}"] if renderer else []
    with chromium() as ctx:
        page = ctx.new_page()
        page.goto(url + ("?" + "&".join(params) if params else ""))
        wait_ready(page, timeout_s=60.0)
        page.wait_for_timeout(300)
        tmp = out_png.with_name(f".{out_png.stem}.tmp.png")
        page.locator(element).screenshot(path=str(tmp))
        os.replace(tmp, out_png)
    return out_png


def screenshot_replay(profiles, labels, log, out_png, *, freeze_s: float, renderer: str | None = None) -> Path:
    """Serve the deterministic replay of log in this process and take one picture of the page
    frozen at freeze_s seconds into the log."""

    from gaitfit.viewer._server import ViewerServer
    from gaitfit.viewer._stream import StreamSpec

    srv = ViewerServer(StreamSpec(profiles, labels, log=log), port=0)
    thread = threading.Thread(target=lambda: asyncio.run(srv.serve()), daemon=True)
    thread.start()
    if not srv.started.wait(60):
        raise RuntimeError("the viewer's server did not start")
    try:
        return screenshot_viewer(f"http://127.0.0.1:{srv.port}/", out_png, freeze_s=freeze_s, renderer=renderer)
    finally:
        srv.stop()
        thread.join(10)
