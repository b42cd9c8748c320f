"""The generated leaderboard.html in headless Chromium: every image loads, no console errors.

Chromium is driven through the DevTools protocol over a pipe (``--remote-debugging-pipe``: JSON
messages ending in NUL, commands on fd 3, replies on fd 4); a screenshot of the page is saved
next to it. Skipped where neither Debian's ``chromium-headless-shell`` nor ``chromium`` is
installed (`.ci/run` installs the first).
"""

import base64
import json
import os
import select
import shutil
import subprocess
import time

import pytest

from pam_envs import ENV_IDS
from pam_envs.training.bench import bench
from pam_envs.training.leaderboard import slug
from pam_envs.training.presets import Preset

KNEE, WRIST = (next(i for i in ENV_IDS if i.startswith(f"PAM/{name}-")) for name in ("KneeExo", "WristOrthosis"))
BROWSER = shutil.which("chromium-headless-shell") or shutil.which("chromium")
pytestmark = pytest.mark.skipif(
    BROWSER is None, reason="needs headless Chromium: apt-get install chromium-headless-shell"
)


class DevTools:
    """A Chromium process and its DevTools protocol over a pipe; `events` keeps every event."""

    def __init__(self, browser: str, profile):
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def fds():  # the child's fd 3 reads commands, its fd 4 writes replies
            high = os.dup(to_browser_r), os.dup(from_browser_w)  # neither is 3 or 4 once both are taken
            os.dup2(high[0], 3)
            os.dup2(high[1], 4)

        flags = ["--headless", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 f"--user-data-dir={profile}", "--window-size=1200,900", "about:blank"]
        self.proc = subprocess.Popen([browser, *flags], preexec_fn=fds, pass_fds=(3, 4),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer, self._id, self.events = b"", 0, []

    def _read(self, timeout: float) -> dict:
        deadline = time.time() + timeout
        while b"\0" not in self._buffer:
            if time.time() > deadline:
                raise TimeoutError("no DevTools message from Chromium")
            if not select.select([self._from_browser], [], [], 1.0)[0]:
                continue
            chunk = os.read(self._from_browser, 1 << 16)
            if not chunk:
                raise RuntimeError("Chromium closed its DevTools pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method: str, session: str | None = None, timeout: float = 30, **params) -> dict:
        self._id += 1
        command = {"id": self._id, "method": method, "params": params} | ({"sessionId": session} if session else {})
        os.write(self._to_browser, json.dumps(command).encode() + b"\0")
        while True:
            message = self._read(timeout)
            if message.get("id") == self._id:
                assert "error" not in message, message
                return message["result"]
            self.events.append(message)

    def wait_for(self, method: str, timeout: float = 30) -> dict:
        for event in self.events:
            if event.get("method") == method:
                return event
        while True:
            message = self._read(timeout)
            self.events.append(message)
            if message.get("method") == method:
                return message

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=5)
        except (OSError, RuntimeError, TimeoutError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        os.close(self._to_browser)
        os.close(self._from_browser)


def open_page(browser: str, url: str, profile, screenshot) -> tuple[list, list]:
    """Load `url`; returns (images as [src, complete, naturalWidth], console / log errors) and
    writes the full-page screenshot to `screenshot`."""
    tools = DevTools(browser, profile)
    try:
        target = tools.send("Target.createTarget", url="about:blank")["targetId"]
        session = tools.send("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            tools.send(f"{domain}.enable", session)
        tools.send("Page.navigate", session, url=url)
        tools.wait_for("Page.loadEventFired")
        images = tools.send("Runtime.evaluate", session, returnByValue=True, expression=(
            "[...document.images].map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])"))["result"]["value"]
        shot = tools.send("Page.captureScreenshot", session, format="png", captureBeyondViewport=True)
        screenshot.write_bytes(base64.b64decode(shot["data"]))
        errors = [e for e in tools.events if e.get("method") == "Runtime.exceptionThrown"
                  or (e.get("method") == "Runtime.consoleAPICalled" and e["params"]["type"] in ("error", "assert"))
                  or (e.get("method") == "Log.entryAdded" and e["params"]["entry"]["level"] == "error")]
        return images, errors
    finally:
        tools.close()


def test_the_leaderboard_page_loads_every_image_without_console_errors(tmp_path):
    preset = Preset("browser", seeds=(0, 1), eval_episodes=1, train=(("cmaes", 1),),
                    overrides={"cmaes": {"population": 3}}, env_kwargs={"max_episode_steps": 40})
    out = tmp_path / "bench"
    bench(preset, out, [KNEE, WRIST], workers=1, progress=False)
    page = out / "leaderboard.html"
    assert "base64" not in page.read_text()  # the page links its plots
    screenshot = tmp_path / "leaderboard.png"
    images, errors = open_page(BROWSER, page.as_uri(), tmp_path / "profile", screenshot)
    assert len(images) == 6  # scores, curves, trajectory per env
    assert all(complete and width > 0 for _, complete, width in images), images
    assert errors == []
    # a missing plot is caught: the same check fails on the page without one of its files
    (out / "leaderboard-plots" / f"{slug(KNEE)}-curves.png").unlink()
    images, errors = open_page(BROWSER, page.as_uri(), tmp_path / "profile2", tmp_path / "broken.png")
    assert [src for src, _, width in images if width == 0] == [f"leaderboard-plots/{slug(KNEE)}-curves.png"]
    assert errors, "a failed image load is a console error"
    assert screenshot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and screenshot.stat().st_size > 10_000
