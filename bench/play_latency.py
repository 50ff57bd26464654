"""How quickly the play page answers a person: a key press to its reward, a camera frame to the page.

    .venv/bin/python bench/play_latency.py [--presses 30] [--frames 60]

Runs the play page, the skin reader and the gesture node (landmarks, with its debug image) in
this process, each on its own executor thread, and the page in Debian's headless chromium
(Selenium, chromium-driver).  Key press -> reward: the page's ArrowLeft keydown (its Date.now())
to the first ``/rps/reward`` message this process receives (time.time(); one machine, one clock),
through the WebSocket, the play node's skin array, the skin reader.  Camera frame -> page: a
frame published on the camera topic (time.time()) to its picture loaded in the page (the image's
onload, Date.now()), through the gesture node (landmarks + debug image), the play node's JPEG and
the WebSocket; frames are published 5 a second, under the page's 15, so each one is sent.
Prints the median, p90 and max of each, in ms.  The live session runs each node in its own
process; here they share one, on threads.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rps_common.images import fill_image
from rps_perception.dataset import fit_to_camera, read_rgb
from rps_perception.gesture_node import GestureNode
from rps_perception.skin_reader_node import SkinReaderNode
from rps_play.play_node import PlayNode
from sensor_msgs.msg import Image
from std_msgs.msg import Float32

from rps_common import topics

ROOT = Path(__file__).resolve().parents[1]
PHOTO = ROOT / "tests" / "data" / "real_photos" / "paper" / "handSrc.jpg"
FRAME_GAP_S = 0.2  # between published frames: each is sent to the page (VIEW_RATE_HZ is 15)


def spin(node: Node, ctx: Context) -> SingleThreadedExecutor:
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    threading.Thread(target=ex.spin, daemon=True).start()
    return ex


def chromium(profile: Path):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 f"--user-data-dir={profile}"):  # fmt: skip
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)


def figures(ms: list[float]) -> str:
    a = np.asarray(ms)
    return f"median {np.median(a):.1f} ms, p90 {np.percentile(a, 90):.1f} ms, max {a.max():.1f} ms (n={len(a)})"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--presses", type=int, default=30)
    ap.add_argument("--frames", type=int, default=60)
    args = ap.parse_args()
    if not (shutil.which("chromium") and shutil.which("chromedriver")):
        print("needs Debian's chromium and chromium-driver (bash scripts/system_packages.sh)")
        return 2
    ctx = Context()
    rclpy.init(context=ctx)
    tmp = Path(tempfile.mkdtemp())
    play = PlayNode(context=ctx, parameter_overrides=[Parameter("port", value=0),
                                                       Parameter("session_dir", value=str(tmp))])  # fmt: skip
    skin = SkinReaderNode(context=ctx)
    gesture = GestureNode(context=ctx, parameter_overrides=[Parameter("debug_image", value=True)])
    probe = Node("probe", context=ctx)
    rewards: list[float] = []
    probe.create_subscription(Float32, topics.REWARD, lambda m: rewards.append(time.time()),
                              topics.qos_profile(topics.REWARD))  # fmt: skip
    camera = probe.create_publisher(Image, topics.CAMERA_LEFT, topics.qos_profile(topics.CAMERA_LEFT))
    executors = [spin(n, ctx) for n in (play, skin, gesture, probe)]
    driver = chromium(tmp / "chromium")
    try:
        driver.get(play.server.url)
        js = driver.execute_script
        js("window.loaded = []; document.getElementById('camera').addEventListener('load', "
           "() => window.loaded.push(Date.now()));")
        while not js("return document.getElementById('link').textContent === 'connected'"):
            time.sleep(0.1)
        press_ms = []
        for _ in range(args.presses):
            rewards.clear()
            t_key = js("const t = Date.now(); document.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowLeft'}));"
                       " return t;") / 1000.0  # fmt: skip
            end = time.time() + 2.0
            while not rewards and time.time() < end:
                time.sleep(0.0005)
            if rewards:
                press_ms.append((rewards[0] - t_key) * 1000)
            js("document.dispatchEvent(new KeyboardEvent('keyup', {key: 'ArrowLeft'}));")
            time.sleep(0.3)
        print(f"key press -> /rps/reward: {figures(press_ms)}")
        frame = fit_to_camera(read_rgb(PHOTO))
        sent = []
        js("window.loaded = [];")
        for k in range(args.frames):
            shifted = np.roll(frame, k % 7, axis=1)  # a new frame each time (the node skips repeats)
            sent.append(time.time())
            camera.publish(fill_image(Image(), shifted))
            time.sleep(FRAME_GAP_S)
        time.sleep(0.5)
        loaded = [t / 1000.0 for t in js("return window.loaded;")]
        frame_ms = []
        for t in sent:  # each published frame's first picture loaded after it, within one gap
            later = [x for x in loaded if t <= x < t + FRAME_GAP_S]
            if later:
                frame_ms.append((later[0] - t) * 1000)
        print(f"camera frame -> picture in the page: {figures(frame_ms)} ({len(frame_ms)} of {len(sent)} frames)")
    finally:
        driver.quit()
        for ex in executors:
            ex.shutdown()
        for node in (play, skin, gesture, probe):
            node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    return 0


if __name__ == "__main__":
    sys.exit(main())
