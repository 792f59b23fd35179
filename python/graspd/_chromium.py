"""Pictures of a web page from headless Chromium (Debian's `chromium` package), driven over the
DevTools protocol with the `websockets` package (a dependency of viser): graspd_cli view
--screenshot and the viewer's test (docs/viewer.md). WebGL runs on SwiftShader, Chromium's CPU
renderer, so no GPU or display is needed."""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request

from ._capi import GraspdError

#: Chromium's flags: headless, WebGL on SwiftShader (ANGLE), no sandbox (root in containers).
FLAGS = ("--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--hide-scrollbars",
         "--mute-audio", "--no-first-run", "--no-default-browser-check", "--disable-extensions")

# Closes the viewer's notifications (viser shows "Software WebGL rendering detected" on
# SwiftShader) so they do not cover the scene.
_CLOSE_NOTES = ("document.querySelectorAll('.mantine-Notification-root .mantine-Notification-closeButton,"
                " .mantine-Notifications-root button').forEach(b => b.click()); true")


def find_chromium():
    """The Chromium executable: $GRASPD_CHROMIUM, else chromium / chromium-browser / google-chrome
    on PATH; None when there is none."""
    env = os.environ.get("GRASPD_CHROMIUM")
    if env:
        return env if shutil.which(env) else None
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


class _Page:
    """One DevTools session on a page target."""

    def __init__(self, ws_url):
        from websockets.sync.client import connect

        self.ws = connect(ws_url, max_size=None, open_timeout=10)
        self.next_id = 0

    def call(self, method, timeout=30.0, **params):
        self.next_id += 1
        mid = self.next_id
        self.ws.send(json.dumps({"id": mid, "method": method, "params": params}))
        end = time.monotonic() + timeout
        while True:
            msg = json.loads(self.ws.recv(timeout=max(0.1, end - time.monotonic())))
            if msg.get("id") == mid:
                if "error" in msg:
                    raise GraspdError(f"Chromium DevTools {method}: {msg['error'].get('message')}")
                return msg.get("result", {})

    def eval(self, js):
        r = self.call("Runtime.evaluate", expression=js, returnByValue=True, awaitPromise=True)
        return r.get("result", {}).get("value")


def screenshot(url, path, size=(1280, 800), timeout=60.0, ready_text="contacts", settle=0.5):
    """Load `url` in headless Chromium at `size` (w, h) pixels, wait until the page's text holds
    `ready_text` (the viewer writes "contacts" once a grasp is drawn) and its first frame is drawn,
    close its notifications, wait `settle` seconds and write a PNG to `path`; returns path. GraspdError when Chromium
    is missing, does not start or the page does not get ready within `timeout` seconds."""
    exe = find_chromium()
    if exe is None:
        raise GraspdError("no Chromium found (apt-get install chromium, or set GRASPD_CHROMIUM)")
    w, h = (int(s) for s in size)
    tmp = tempfile.mkdtemp(prefix="graspd-chromium-")
    log = open(os.path.join(tmp, "chromium.log"), "wb")
    proc = subprocess.Popen([exe, *FLAGS, "--remote-debugging-port=0", f"--user-data-dir={tmp}",
                             f"--window-size={w},{h}", "about:blank"], stdout=log, stderr=subprocess.STDOUT)
    page = None
    try:
        end = time.monotonic() + timeout
        port_file = os.path.join(tmp, "DevToolsActivePort")
        while not (os.path.exists(port_file) and open(port_file).read().strip()):
            if proc.poll() is not None or time.monotonic() > end:
                raise GraspdError(f"Chromium ({exe}) did not start: {_tail(tmp)}")
            time.sleep(0.05)
        port = int(open(port_file).read().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as resp:
            targets = [t for t in json.load(resp) if t.get("type") == "page"]
        if not targets:
            raise GraspdError("Chromium opened no page")
        page = _Page(targets[0]["webSocketDebuggerUrl"])
        page.call("Emulation.setDeviceMetricsOverride", width=w, height=h, deviceScaleFactor=1, mobile=False)
        page.call("Page.navigate", url=url)
        check = f"document.body !== null && document.body.innerText.includes({json.dumps(ready_text)})"
        while not page.eval(check):
            if time.monotonic() > end:
                raise GraspdError(f"the page at {url} did not show {ready_text!r} within {timeout:g} s")
            time.sleep(0.2)
        # The first capture waits for the first frame (SwiftShader compiles the shaders: most of
        # the time); then the notifications go and the picture is taken.
        page.call("Page.captureScreenshot", timeout=max(1.0, end - time.monotonic()), format="png")
        page.eval(_CLOSE_NOTES)
        time.sleep(settle)
        png = base64.b64decode(page.call("Page.captureScreenshot", format="png")["data"])
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "wb") as f:
            f.write(png)
        return path
    finally:
        if page is not None:
            try:
                page.call("Browser.close", timeout=5)
            except Exception:  # noqa: BLE001 - closing anyway
                pass
            page.ws.close()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()
        shutil.rmtree(tmp, ignore_errors=True)


def _tail(tmp):
    try:
        with open(os.path.join(tmp, "chromium.log"), "rb") as f:
            return f.read()[-2000:].decode(errors="replace").strip() or "no output"
    except OSError:
        return "no output"
