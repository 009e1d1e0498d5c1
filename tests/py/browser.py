"""Debian's headless Chromium driven through the DevTools protocol (websocket-client), for the
tests of pages that must work in a real browser (the replay, DESIGN §14).

    with Chromium(tmp_path) as page:
        page.open(path)                      # a file:// URL, waits for the load event
        page.evaluate("window.replay.setTime(10)")
        page.screenshot(tmp_path / "t10.png")
        assert not page.errors() and not page.requests_off_disk()

The browser runs with a profile of its own in a temporary directory, software WebGL
(SwiftShader: there is no GPU), no background networking, and is ended at exit.
"""

from __future__ import annotations

import base64
import itertools
import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
import websocket

#: URL schemes a page opened from disk may use without touching any network.
LOCAL_SCHEMES = ("file:", "data:", "blob:", "about:")
FLAGS = ["--headless", "--no-sandbox", "--remote-debugging-port=0", "--no-first-run",
         "--no-default-browser-check", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-extensions",
         "--disable-default-apps", "--metrics-recording-only", "--mute-audio",
         "--hide-scrollbars", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def chromium_binary() -> str:
    """Debian's chromium (build/setup.sh installs it); skipped only where apt cannot be."""
    exe = shutil.which("chromium")
    if exe:
        return exe
    if shutil.which("apt-get"):
        pytest.fail("chromium is not installed: run build/setup.sh (make setup)")
    pytest.skip("no Debian chromium on this system (not a Debian machine: apt-get is missing)")


class Chromium:
    """One headless browser and one page (tab) in it."""

    def __init__(self, folder: Path, width: int = 1280, height: int = 760,
                 timeout: float = 60.0) -> None:
        self.folder = Path(folder)
        self.width, self.height, self.timeout = width, height, timeout
        self.events: list[dict] = []
        self._ids = itertools.count(1)
        self.proc: subprocess.Popen | None = None
        self.ws: websocket.WebSocket | None = None

    def __enter__(self) -> "Chromium":
        profile = self.folder / "chromium-profile"
        profile.mkdir(parents=True, exist_ok=True)
        (profile / "DevToolsActivePort").unlink(missing_ok=True)  # a former browser's port
        self.log = open(self.folder / "chromium.log", "wb")
        self.proc = subprocess.Popen(
            [chromium_binary(), *FLAGS, f"--user-data-dir={profile}",
             f"--window-size={self.width},{self.height}", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log, start_new_session=True)
        try:
            self._connect(profile / "DevToolsActivePort")
            target = self.call("Target.createTarget", url="about:blank")["targetId"]
            self.session = self.call("Target.attachToTarget", targetId=target,
                                     flatten=True)["sessionId"]
            for domain in ("Page", "Runtime", "Log", "Network"):
                self.call(f"{domain}.enable", session=True)
            self.call("Emulation.setDeviceMetricsOverride", session=True, width=self.width,
                      height=self.height, deviceScaleFactor=1, mobile=False)
        except BaseException:
            self.__exit__()
            raise
        return self

    def _connect(self, port_file: Path) -> None:
        deadline = time.monotonic() + self.timeout
        while not (port_file.is_file() and len(port_file.read_text().split()) >= 2):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"chromium did not start (see {self.log.name})")
            time.sleep(0.05)
        port, path = port_file.read_text().split()[:2]
        # No Origin header: Chromium refuses DevTools connections from origins it was not told.
        self.ws = websocket.create_connection(f"ws://127.0.0.1:{port}{path}",
                                              timeout=self.timeout, suppress_origin=True)

    def __exit__(self, *exc: object) -> None:
        if self.ws is not None:
            try:
                self.ws.send(json.dumps({"id": next(self._ids), "method": "Browser.close"}))
            except (OSError, websocket.WebSocketException):
                pass
            self.ws.close()
        if self.proc is not None:
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)  # its own session: only its processes
                self.proc.wait()
        if hasattr(self, "log"):
            self.log.close()

    def call(self, method: str, session: bool = False, **params) -> dict:
        """Sends one DevTools command (to the page's session if `session`) and returns its
        result; events received meanwhile are kept in self.events."""
        msg = {"id": next(self._ids), "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        self.ws.send(json.dumps(msg))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == msg["id"]:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error'].get('message')}")
                return reply.get("result", {})
            self.events.append(reply)

    def _wait_event(self, name: str, seen: int = 0) -> dict:
        """The first event `name` from self.events[seen] on, waiting for it if need be."""
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            for e in self.events[seen:]:
                if e.get("method") == name:
                    return e
            seen = len(self.events)
            self.events.append(json.loads(self.ws.recv()))
        raise TimeoutError(f"no {name} within {self.timeout} s")

    def open(self, path: Path) -> None:
        """Navigates to a file and waits for its load event."""
        seen = len(self.events)  # the load event of this navigation, not of a former one
        self.call("Page.navigate", session=True, url=Path(path).resolve().as_uri())
        self._wait_event("Page.loadEventFired", seen)

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page (promises awaited)."""
        r = self.call("Runtime.evaluate", session=True, expression=expression,
                      returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            d = r["exceptionDetails"]
            raise RuntimeError(f"{expression}: {d.get('exception', {}).get('description') or d}")
        return r["result"].get("value")

    def screenshot(self, path: Path) -> bytes:
        """The page as a PNG, written to path; returns the bytes."""
        data = base64.b64decode(self.call("Page.captureScreenshot", session=True,
                                          format="png")["data"])
        Path(path).write_bytes(data)
        return data

    def errors(self) -> list[str]:
        """Console errors, uncaught exceptions and error log entries of the page so far."""
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append("console: " + " ".join(str(a.get("value", a.get("description")))
                                                  for a in p.get("args", [])))
            elif m == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                out.append("exception: " + str(d.get("exception", {}).get("description")
                                               or d.get("text")))
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                out.append("log: " + p["entry"].get("text", ""))
        return out

    def requests(self) -> list[str]:
        """Every URL the page requested."""
        return [e["params"]["request"]["url"] for e in self.events
                if e.get("method") == "Network.requestWillBeSent"]

    def requests_off_disk(self) -> list[str]:
        """The requested URLs that would leave the machine's disk (any network scheme)."""
        return [u for u in self.requests() if not u.startswith(LOCAL_SCHEMES)]
