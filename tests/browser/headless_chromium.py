"""Drives Debian's headless Chromium over the DevTools protocol for the
browser tests: through --remote-debugging-pipe (fd 3 in, fd 4 out, messages
ended by NUL), so no port is opened at all. Records every exception, console
error and log error the page reports.

    with Browser() as browser:
        page = browser.open("file:///tmp/replay.html#t=end")
        page.evaluate("document.title")
        page.key("End")
        png = page.screenshot()
        page.errors   # [] when the page reported no error
"""

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time

# Headless, and no traffic: this machine's network is closed, and Chromium's
# background services would only fail to connect.
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--mute-audio", "--hide-scrollbars"]


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Page:
    def __init__(self, browser, session):
        self.browser = browser
        self.session = session
        self.errors = []

    def send(self, method, **params):
        return self.browser.send(method, params, self.session)

    def evaluate(self, expression):
        result = self.send("Runtime.evaluate", expression=expression, returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def key(self, key, code=None):
        # A key press as the page sees it: keydown with its key name.
        for kind in ("keyDown", "keyUp"):
            self.send("Input.dispatchKeyEvent", type=kind, key=key, code=code or key,
                      windowsVirtualKeyCode={"End": 35, "Home": 36, "ArrowLeft": 37,
                                             "ArrowRight": 39, " ": 32}.get(key, 0))

    def screenshot(self):
        return base64.b64decode(self.send("Page.captureScreenshot", format="png")["data"])


class Browser:
    def __init__(self, width=1280, height=900, timeout=30):
        self.chromium = find_chromium()
        if not self.chromium:
            raise FileNotFoundError("no chromium on PATH (scripts/install-deps installs Debian's)")
        self.size = (width, height)
        self.timeout = timeout
        self.next_id = 0
        self.pages = {}
        self.buffer = b""

    def __enter__(self):
        self.profile = tempfile.mkdtemp(prefix="forage-chromium-")
        to_browser = os.pipe()
        from_browser = os.pipe()
        command = [self.chromium, *FLAGS, f"--user-data-dir={self.profile}",
                   f"--window-size={self.size[0]},{self.size[1]}", "--remote-debugging-pipe",
                   "about:blank"]
        # bash puts the pipes on the fds Chromium reads (3) and writes (4).
        self.proc = subprocess.Popen(
            ["bash", "-c", f'exec "$@" 3<&{to_browser[0]} 4>&{from_browser[1]}', "chromium",
             *command],
            pass_fds=(to_browser[0], from_browser[1]), stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)
        os.close(to_browser[0])
        os.close(from_browser[1])
        self.write_fd, self.read_fd = to_browser[1], from_browser[0]
        return self

    def __exit__(self, *exc):
        try:
            self.send("Browser.close", {})
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self.write_fd)
        os.close(self.read_fd)
        shutil.rmtree(self.profile, ignore_errors=True)

    def read_message(self, deadline):
        while b"\0" not in self.buffer:
            if time.monotonic() > deadline:
                raise TimeoutError("chromium did not answer in time")
            chunk = os.read(self.read_fd, 1 << 16)
            if not chunk:
                raise RuntimeError("chromium closed its DevTools pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def handle_event(self, message):
        page = self.pages.get(message.get("sessionId"))
        method, params = message.get("method"), message.get("params", {})
        if page is None:
            return
        if method == "Runtime.exceptionThrown":
            details = params["exceptionDetails"]
            page.errors.append("exception: " + details.get("exception", {}).get(
                "description", details.get("text", "")))
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            page.errors.append("console: " + " ".join(
                str(a.get("value", a.get("description", ""))) for a in params.get("args", [])))
        elif method == "Log.entryAdded" and params["entry"]["level"] == "error":
            page.errors.append("log: " + params["entry"]["text"])
        elif method == "Page.loadEventFired":
            page.loaded = True

    def send(self, method, params, session=None):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        os.write(self.write_fd, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            reply = self.read_message(deadline)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.handle_event(reply)

    def wait_for_event(self, condition):
        """Reads events until `condition()` holds (it is about the events seen)."""
        deadline = time.monotonic() + self.timeout
        while not condition():
            self.handle_event(self.read_message(deadline))

    def open(self, url):
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"]
        page = Page(self, session)
        page.loaded = False
        self.pages[session] = page
        for domain in ("Runtime", "Log", "Page"):
            page.send(domain + ".enable")
        page.send("Emulation.setDeviceMetricsOverride", width=self.size[0], height=self.size[1],
                  deviceScaleFactor=1, mobile=False)
        page.send("Page.navigate", url=url)
        self.wait_for_event(lambda: page.loaded)
        return page
