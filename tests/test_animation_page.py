"""The --animate page in a real browser: the scrubber, step forward/back and the keys move the map and the panel.

Headless Chromium (Debian's package) is driven over its DevTools protocol on a pipe
(``--remote-debugging-pipe``: fds 3 and 4, NUL-separated JSON), so nothing listens
on any port and no client library is needed; the page is loaded from a file:// URL.
"""

from __future__ import annotations

import base64
import copy
import fcntl
import io
import json
import os
import select
import shutil
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import Point

from semplan.execution import parse_scenario, simulate
from semplan.render.animate import render_animation_html
from semplan.render.svg import CLOSED_COLOUR, OPEN_COLOUR, Canvas
from semplan.render.table import sensor_changes
from test_execution_support import RuleStrategy, beer_rule, beer_spec, beer_start
from test_execution_sync import ThroughThePorch, compiled

CHROMIUM = Path("/usr/bin/chromium")
#: no answer from the browser in this long means it is stuck: the test fails instead of hanging
ANSWER_SECONDS = 30.0

#: a promise that resolves after ten animation frames: long enough for a playing page to move on
FRAMES = "new Promise(done => { let n = 10; (function wait() { --n ? requestAnimationFrame(wait) : done(); })(); })"

SCENARIO = """\
person: bedroom
events:
  - when: {after_passing: bedroom_door}
    close: bedroom_door
  - when: {robot_enters: fridge}
    move_person: living_room
"""


class Browser:
    """Headless Chromium on the DevTools pipe: ``call`` sends one command and waits for its answer."""

    def __init__(self, profile: Path):
        to_browser, self._to_browser = os.pipe()
        self._from_browser, from_browser = os.pipe()
        # the browser's ends move to 10 and up, so that putting them on 3 and 4 overwrites none of them
        to_browser, from_browser = (self._above_nine(fd) for fd in (to_browser, from_browser))
        flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--remote-debugging-pipe", f"--user-data-dir={profile}", "--window-size=1500,1100", "about:blank"]
        # the browser reads commands on fd 3 and answers on fd 4 (bash: dash takes no descriptor above 9)
        self.process = subprocess.Popen(
            ["/bin/bash", "-c", f'exec "$0" "$@" 3<&{to_browser} 4>&{from_browser} {to_browser}<&- {from_browser}>&-',
             str(CHROMIUM), *flags],
            pass_fds=(to_browser, from_browser), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        os.close(to_browser)
        os.close(from_browser)
        self._buffer, self._next_id, self.events, self.session, self.url = b"", 0, [], None, None

    @staticmethod
    def _above_nine(fd: int) -> int:
        moved = fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
        os.close(fd)
        return moved

    def _message(self) -> dict:
        deadline = time.monotonic() + ANSWER_SECONDS
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._from_browser], [], [], left)[0]:
                raise TimeoutError(f"chromium did not answer within {ANSWER_SECONDS:.0f} s")
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                raise ConnectionError("chromium closed its DevTools pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method: str, **params) -> dict:
        self._next_id += 1
        command = {"id": self._next_id, "method": method, "params": params}
        if self.session is not None and not method.startswith("Target."):
            command["sessionId"] = self.session
        os.write(self._to_browser, json.dumps(command).encode() + b"\0")
        while True:
            message = self._message()
            if message.get("id") == self._next_id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})
            self.events.append(message)

    def wait_for(self, method: str) -> dict:
        while True:
            for event in self.events:
                if event.get("method") == method:
                    self.events.remove(event)
                    return event
            self.events.append(self._message())

    def open(self, url: str) -> None:
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Network"):
            self.call(f"{domain}.enable")
        self.call("Page.navigate", url=url)
        self.url = url
        self.wait_for("Page.loadEventFired")

    def js(self, expression: str):
        answer = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in answer:
            raise RuntimeError(f"{expression}: {answer['exceptionDetails']}")
        return answer["result"].get("value")

    def click(self, x: float, y: float) -> None:
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left", clickCount=1)

    def click_on(self, selector: str, fraction: float = 0.5) -> None:
        """A real mouse click ``fraction`` of the way across the element."""
        box = self.js(f"(r => [r.left, r.top, r.width, r.height])(document.querySelector({json.dumps(selector)}).getBoundingClientRect())")
        self.click(box[0] + fraction * box[2], box[1] + box[3] / 2)

    def key(self, name: str, code: int) -> None:
        for kind in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", type=kind, key=name, code=name, windowsVirtualKeyCode=code)

    def close(self) -> None:
        try:
            self.call("Browser.close")
        except (OSError, TimeoutError, ConnectionError, RuntimeError):
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)


@pytest.fixture(scope="module")
def trace(house, roadmap):
    scenario = parse_scenario(SCENARIO, "s.yaml")
    return simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap, scenario)


@contextmanager
def opened(page_text: str, folder: Path):
    """A fresh browser showing ``page_text`` from a file in ``folder``; skips when there is no Chromium."""
    if not CHROMIUM.exists():
        pytest.skip("the browser test needs Debian's chromium at /usr/bin/chromium (apt-get install chromium)")
    html = folder / "run.html"
    html.write_text(page_text, encoding="utf-8")
    browser = Browser(folder / "profile")
    try:
        browser.open(html.as_uri())
        yield browser
    finally:
        browser.close()
        shutil.rmtree(folder / "profile", ignore_errors=True)


@pytest.fixture(scope="module")
def page(house, trace, tmp_path_factory):
    with opened(render_animation_html(house, trace), tmp_path_factory.mktemp("animation")) as browser:
        yield browser


def pose_at(trace, t: float) -> tuple[float, float]:
    """The robot's pose in the trace at ``t``: between the recorded points of the step under way."""
    for step in trace.steps:
        if step.start_time <= t <= step.end_time and len(step.times) > 1:
            xs, ys = zip(*step.path)
            return float(np.interp(t, step.times, xs)), float(np.interp(t, step.times, ys))
    raise AssertionError(f"no step under way at {t}")


def drawn_robot(page) -> tuple[float, float]:
    """Where the page drew the robot's centre, in the SVG's own pixels."""
    return tuple(page.js(
        "(() => { const svg = document.querySelector('#map svg'), c = document.querySelector('#robot circle');"
        " const m = svg.getScreenCTM().inverse().multiply(c.getScreenCTM()); return [m.e, m.f]; })()"))


def door_stroke(page, name: str) -> str:
    return page.js(f"document.querySelector('[data-openable={json.dumps(name)}]').parentElement.getAttribute('stroke')")


def shown(page, selector: str) -> list[str]:
    """The text of each element matching ``selector`` whose group is visible."""
    return page.js(
        f"[...document.querySelectorAll({json.dumps(selector)})].filter(e => e.closest('g[visibility]')"
        ".getAttribute('visibility') === 'visible').map(e => e.textContent)")


def scrub(page, t: float) -> float:
    """Move the scrubber to ``t`` as a drag would (value, then an input event); the time the page shows."""
    page.js(f"(s => {{ s.value = {t}; s.dispatchEvent(new Event('input')); }})(document.getElementById('scrubber'))")
    return float(page.js("document.getElementById('scrubber').value"))


def panel(page) -> dict:
    return page.js("({number: document.getElementById('step-number').textContent,"
                   " words: document.getElementById('step-words').textContent,"
                   " sensors: document.getElementById('step-sensors').textContent,"
                   " events: [...document.querySelectorAll('#step-events li')].map(li => li.textContent),"
                   " time: +document.getElementById('scrubber').value})")


def test_the_page_runs_without_errors_and_fetches_nothing(page):
    assert [e for e in page.events if e.get("method") == "Runtime.exceptionThrown"] == []
    requests = [e["params"]["request"]["url"] for e in page.events if e.get("method") == "Network.requestWillBeSent"]
    assert requests == [page.url]
    resources = page.js("performance.getEntriesByType('resource').map(e => e.name)")
    assert resources == []
    assert page.js("document.querySelectorAll('script[src], link[href], img[src], iframe').length") == 0


def test_the_scrubber_puts_the_robot_where_the_trace_has_it(house, trace, page):
    canvas = Canvas(house)
    moving = [s for s in trace.steps if s.moved]
    times = [s.times[len(s.times) // 3] for s in moving] + [(s.start_time + s.end_time) / 2 for s in moving]
    for t in times:
        assert scrub(page, t) == pytest.approx(t, abs=1e-3)
        expected = canvas.xy(*pose_at(trace, t))
        assert drawn_robot(page) == pytest.approx(expected, abs=0.6), f"t={t}"
    # a real click on the bar: wherever it lands, the robot stands where the trace had it then
    total = trace.steps[-1].end_time
    for fraction in (0.2, 0.45, 0.7, 0.9):
        page.click_on("#scrubber", fraction)
        t = float(page.js("document.getElementById('scrubber').value"))
        assert 0.0 < t < total
        assert page.js("document.getElementById('clock').textContent") == f"{t:.1f}"
        assert drawn_robot(page) == pytest.approx(canvas.xy(*pose_at(trace, t)), abs=0.6), f"t={t}"
        assert page.js("document.getElementById('play').textContent") == "play"  # scrubbing pauses


def state_at(changes, first, t: float):
    """The value at ``t`` of something that starts as ``first`` and changes by ``(t, value)``."""
    value = first
    for when, changed in changes:
        if when <= t:
            value = changed
    return value


def test_doors_objects_and_the_person_follow_the_scrubber(house, trace, page):
    canvas = Canvas(house)
    changed_at = sorted({t for t, *_ in trace.openings} | {t for t, *_ in trace.object_moves} | {t for t, _ in trace.person_moves})
    assert len(changed_at) >= 5  # the scenario: three bedroom_door changes, the fridge, the beer, the person
    for t in [0.2] + [c + d for c in changed_at for d in (-0.3, 0.3)]:
        scrub(page, t)
        for name, first in trace.initial_world["open"].items():
            is_open = state_at([(when, v) for when, n, v in trace.openings if n == name], first, t)
            assert door_stroke(page, name) == (OPEN_COLOUR if is_open else CLOSED_COLOUR), f"{name} at t={t}"
        places = {name: state_at([(when, p) for when, n, p in trace.object_moves if n == name], first, t)
                  for name, first in trace.initial_world["objects"].items()}
        assert sorted(shown(page, "g.carried text")) == sorted(n for n, p in places.items() if p == "robot"), f"t={t}"
        assert sorted(shown(page, "g.object text")) == sorted(n for n, p in places.items() if p != "robot"), f"t={t}"
        person = state_at(trace.person_moves, trace.initial_world["person"], t)
        centres = page.js(
            "[...document.querySelectorAll('g.person')].filter(g => g.getAttribute('visibility') === 'visible')"
            ".map(g => { const c = g.querySelector('circle'); return [+c.getAttribute('cx'), +c.getAttribute('cy')]; })")
        assert len(centres) == 1, f"t={t}"
        x, y = centres[0][0] / canvas.scale + canvas.xmin, canvas.ymax - centres[0][1] / canvas.scale
        assert house.region(person).polygon.contains(Point(x, y)), f"the person is drawn outside {person} at t={t}"
    # the scenario's own story: the person closed bedroom_door behind the robot, the robot reopened it
    assert [v for _, n, v in trace.openings if n == "bedroom_door"] == [True, False, True]
    assert trace.person_moves and trace.person_moves[0][1] == "living_room"


def test_step_buttons_and_arrow_keys_walk_the_steps(house, trace, page):
    canvas = Canvas(house)

    def expect(position: int) -> None:
        step = trace.steps[position]
        previous = trace.steps[position - 1].sensors if position else None
        shown_now = panel(page)
        assert shown_now["number"] == f"step {step.index}"
        assert shown_now["words"] == step.words
        assert shown_now["sensors"] == sensor_changes(previous, step.sensors)
        assert shown_now["events"] == list(step.events)
        assert shown_now["time"] == pytest.approx(step.start_time, abs=1e-3)
        assert drawn_robot(page) == pytest.approx(canvas.xy(*step.path[0]), abs=0.6)
        rows = page.js("[...document.querySelectorAll('#steps tr.current')].map(r => r.dataset.step)")
        assert rows == [str(position)]

    scrub(page, 0.0)
    expect(0)
    for position in range(1, 5):
        page.click_on("#forward")
        expect(position)
    page.click_on("#back")
    expect(3)
    assert any("closes bedroom_door" in e for e in panel(page)["events"])
    page.key("ArrowRight", 39)
    page.key("ArrowRight", 39)
    expect(5)
    page.key("ArrowLeft", 37)
    expect(4)
    for _ in range(len(trace.steps) + 2):  # stepping past the last step stays on it
        page.key("ArrowRight", 39)
    expect(len(trace.steps) - 1)
    page.click_on("#steps tr[data-step='2']")
    expect(2)
    # with the scrubber focused the arrows still step (they do not nudge the bar)
    page.click_on("#scrubber", 0.3)
    t = float(page.js("document.getElementById('scrubber').value"))
    under_way = max(i for i, s in enumerate(trace.steps) if s.start_time <= t)
    assert page.js("document.activeElement.id") == "scrubber"
    page.key("ArrowRight", 39)
    expect(under_way + 1)


def test_play_runs_the_clock_forward_and_pause_stops_it(page):
    scrub(page, 0.0)
    page.click_on("#play")
    assert page.js("document.getElementById('play').textContent") == "pause"
    # the clock moves on, frame by frame (no wall-clock time is asserted: the browser answers within ANSWER_SECONDS)
    page.js("new Promise(done => { const s = document.getElementById('scrubber');"
            " (function wait() { +s.value > 0 ? done() : requestAnimationFrame(wait); })(); })")
    page.click_on("#play")
    assert page.js("document.getElementById('play').textContent") == "play"
    stopped = float(page.js("document.getElementById('scrubber').value"))
    assert stopped > 0.0
    page.js(FRAMES)
    assert float(page.js("document.getElementById('scrubber').value")) == stopped


def test_screenshot_shows_the_robot_where_the_dom_says(trace, page, tmp_path):
    from PIL import Image

    moving = next(s for s in trace.steps if s.moved)
    scrub(page, (moving.start_time + moving.end_time) / 2)
    x, y = page.js("(r => [r.left + r.width / 2, r.top + r.height / 2])"
                   "(document.querySelector('#robot circle').getBoundingClientRect())")
    png = base64.b64decode(page.call("Page.captureScreenshot", format="png")["data"])
    (tmp_path / "animation.png").write_bytes(png)
    if os.environ.get("SEMPLAN_SCREENSHOT"):
        Path(os.environ["SEMPLAN_SCREENSHOT"]).write_bytes(png)
    image = Image.open(io.BytesIO(png)).convert("RGB")
    assert image.getpixel((round(x), round(y))) == (0x1F, 0x77, 0xB4)  # the robot's blue
    words = panel(page)["words"]
    assert words == moving.words


def test_words_cannot_end_the_pages_data_or_script(house, trace):
    """Step words and names go into the page as data: a '</script>' in them stays text."""
    hostile = copy.deepcopy(trace)
    hostile.steps[0].words = "stay </script><script>alert(1)</script> <!-- here"
    page = render_animation_html(house, hostile)
    opening = '<script type="application/json" id="run">'
    data = page[page.index(opening) + len(opening):]
    run = json.loads(data[: data.index("</script>")])
    assert run["steps"][0]["words"] == hostile.steps[0].words
    assert page.count("<script") == 2 and "<script>alert" not in page


def test_the_rule_broken_stands_beside_the_map_at_its_step(tmp_path):
    strategy, floorplan, _ = compiled(tmp_path)
    trace = simulate(strategy, floorplan, ThroughThePorch(floorplan), None, max_steps=8)
    broken = trace.outcome.violation
    with opened(render_animation_html(floorplan, trace), tmp_path) as page:
        for position, step in enumerate(trace.steps):
            page.js(f"document.querySelector('#steps tr[data-step=\"{position}\"]').click()")
            said = page.js("document.getElementById('step-broke').textContent")
            assert said == (broken.describe() if step.index == broken.step else ""), f"step {step.index}"
        assert "always avoid porch" in broken.describe()
