"""The web console (`mgc teleop FILE.mg`): who may connect (token, Host, Origin), and a real browser — headless
Chromium driven by Playwright — typing a command, seeing the robot's report appear and the arm move."""
from __future__ import annotations

import base64
import http.client
import os
import socket
import tempfile
import time

import pytest

import browser  # tests/browser.py

import dsl
import grammars
from kinematics import load_scene, load_urdf, make_simulation
from mgc.run import find_scene, motion_registry
from mgc.teleop import Session, World
from mgc.teleop.console import Console, completions

PICK_UP = grammars.path("pick_up.mg")



@pytest.fixture(scope="module")
def console():
    scene = load_scene(find_scene(PICK_UP))
    session = Session(dsl.load(PICK_UP), World(make_simulation(scene, load_urdf(scene.robot)), motion_registry()),
                      lambda e: None)
    c = Console(session, "pick_up.mg", speed=4.0)
    url = c.start()
    yield c, url
    c.stop()
    session.close()


def request(c: Console, path: str, headers: dict | None = None) -> tuple[int, bytes]:
    conn = http.client.HTTPConnection("127.0.0.1", c.gate.port, timeout=20)
    conn.request("GET", path, headers={"Host": f"127.0.0.1:{c.gate.port}", **(headers or {})})
    response = conn.getresponse()
    body = response.read()
    conn.close()
    return response.status, body


def handshake(c: Console, path: str, origin: str) -> int:
    """The status line of a websocket opening handshake (101 when accepted)."""
    key = base64.b64encode(os.urandom(16)).decode()
    with socket.create_connection(("127.0.0.1", c.gate.port), timeout=20) as s:
        s.sendall((f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{c.gate.port}\r\nUpgrade: websocket\r\n"
                   f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
                   f"Sec-WebSocket-Protocol: viser-v1\r\nOrigin: {origin}\r\n\r\n").encode())
        line = s.recv(200).split(b"\r\n", 1)[0].decode()
    return int(line.split()[1])


def test_the_console_binds_this_machine_and_asks_for_its_token(console):
    c, url = console
    assert url.startswith(f"http://127.0.0.1:{c.gate.port}/{c.gate.token}/") and len(c.gate.token) >= 24
    assert request(c, f"/{c.gate.token}/")[0] == 200
    status, body = request(c, "/")
    assert status == 403 and b"token" in body
    assert request(c, "/not-the-token/")[0] == 403
    wrong_last = "y" if c.gate.token.endswith("x") else "x"     # a token one character off
    assert request(c, f"/{c.gate.token[:-1]}{wrong_last}/")[0] == 403


def test_requests_from_another_origin_or_host_are_refused(console):
    c, _ = console
    token = c.gate.token
    assert request(c, f"/{token}/", {"Host": f"evil.example:{c.gate.port}"})[0] == 403     # DNS rebinding
    assert request(c, f"/{token}/", {"Origin": "http://evil.example"})[0] == 403
    assert handshake(c, f"/{token}", "http://evil.example") == 403
    assert handshake(c, "/", f"http://127.0.0.1:{c.gate.port}") == 403
    assert handshake(c, f"/{token}", f"http://127.0.0.1:{c.gate.port}") == 101


def test_completions_come_from_the_lexicon():
    phrases = sorted({e.text.lower() for e in dsl.load(PICK_UP).lexicon})
    assert "robot pick up" in completions(phrases, "robot pi")
    assert set(completions(phrases, "move")) == {"move to", "move to near", "move hand to", "move right hand to"}


@pytest.mark.slow
def test_a_browser_types_a_command_sees_the_report_and_the_arm_move(console):
    sync_api = browser.playwright_sync()
    c, url = console
    with sync_api.sync_playwright() as pw, tempfile.TemporaryDirectory() as profile:
        window = pw.chromium.launch_persistent_context(profile, executable_path=browser.CHROMIUM, headless=True,
                                                        args=browser.CHROMIUM_FLAGS, viewport={"width": 1400, "height": 850})
        try:
            page = window.new_page()
            page.set_default_timeout(180_000)        # a loaded CI machine renders slowly
            page.goto(url)
            page.wait_for_selector("text=TCP at", timeout=180_000)
            before = page.inner_text("body")
            assert "at rest" in before
            page.locator(COMMAND_BOX).fill("pick up the block")
            page.get_by_role("button", name="Send").click()
            page.wait_for_selector("text=moving:", timeout=180_000)        # the arm moves, live
            moving = tcp_of(page.inner_text("body"))
            page.wait_for_selector("text=I have done: pick up the block.", timeout=240_000)
            after = page.inner_text("body")
            assert "pick_up(the(block))" in after and "MOVE_HAND_UP(block1) ok" in after
            assert tcp_of(before) != tcp_of(after) and moving != tcp_of(before)
            assert tcp_of(after)[2] > 0.15     # the hand is up with the block (it lay on the ground, its centre at 0.025 m)
        finally:
            window.close()


COMMAND_BOX = "xpath=//label[normalize-space()='Command']/ancestor::div[contains(@class, 'mantine-Flex-root')][1]//input"
"""The text input in the row labelled "Command" (viser's label does not point at its input)."""


def tcp_of(text: str) -> tuple[float, ...]:
    inside = text.split("TCP at (", 1)[1].split(")", 1)[0]
    return tuple(float(v) for v in inside.split(","))


def test_garbage_on_the_websocket_closes_that_connection_only(console):
    from websockets.sync.client import connect

    c, _ = console
    origin = f"http://127.0.0.1:{c.gate.port}"
    with connect(f"ws://127.0.0.1:{c.gate.port}/{c.gate.token}", origin=origin, subprotocols=["viser-v1"],
                 open_timeout=30) as ws:
        for junk in (b"\x00\xff garbage", "not msgpack", b""):
            try:
                ws.send(junk)
            except Exception:
                break
    assert request(c, f"/{c.gate.token}/")[0] == 200          # the console still serves
    assert c.clock is not None and not c.clock.errors          # and the control loop runs on
