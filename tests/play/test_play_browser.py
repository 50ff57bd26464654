"""A live session played in a real headless browser (Debian's chromium, driven by Selenium through
chromium-driver), as a person plays it: the page shows the camera and the robot's move, a held
arrow key touches the robot (skin arrays in the bag, a reward of the right sign), the pathways
panel follows the learner, "teach me your hand" trains and switches the model, and Ctrl-C ends
the session with its bag, summary and report.  RPS_SCREENSHOT=PATH keeps the page's screenshot
(docs/figures/play.png is made so)."""

import json
import os
import shutil
import signal
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest
from rps_session.bag_reader import read_bag

from rps_common import topics

ROOT = Path(__file__).resolve().parents[2]
PHOTOS = ROOT / "tests" / "data" / "real_photos"
CHROMEDRIVER = shutil.which("chromedriver")
CHROMIUM = shutil.which("chromium")

pytestmark = pytest.mark.skipif(not (CHROMEDRIVER and CHROMIUM), reason="chromium and chromium-driver not installed")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def state(url: str) -> dict | None:
    try:
        with urllib.request.urlopen(url + "api/state", timeout=2) as r:
            return json.loads(r.read())
    except OSError:
        return None


def wait(cond, timeout: float, step: float = 0.2):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = cond()
        if value:
            return value
        time.sleep(step)
    return cond()


def browser(tmp_path: Path):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-quic", "--window-size=1500,1150", f"--user-data-dir={tmp_path / 'chromium'}"):  # fmt: skip
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


def test_a_person_plays_a_live_session_in_the_browser(tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    port, out = free_port(), tmp_path / "live"
    env = {k: v for k, v in os.environ.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    session = subprocess.Popen(
        ["bash", str(ROOT / "ros2_ws" / "session.sh"), "--live", "--camera", str(PHOTOS), "--port", str(port),
         "--minutes", "10", "--out", str(out), "--no-browser", "--mute"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, start_new_session=True,
    )  # fmt: skip
    url = f"http://127.0.0.1:{port}/"
    driver = None
    failure = None
    try:
        assert wait(lambda: state(url) or session.poll() is not None, 240) and session.poll() is None
        assert wait(lambda: (state(url) or {}).get("trial_count", 0) >= 1, 60)  # the game has started
        driver = browser(tmp_path)
        driver.get(url + "?countdown=1&collect=1")
        js = driver.execute_script
        # the camera's frames and the robot's move at "go"
        assert wait(lambda: js("return document.getElementById('camera').naturalWidth") == 320, 30)
        assert wait(lambda: driver.find_element(By.ID, "robot-move").text in ("rock", "paper", "scissors"), 40)
        assert wait(lambda: js("return document.getElementById('robot-hand').naturalWidth") > 0, 10)
        assert driver.find_element(By.ID, "tutor-move").text in ("paper", "-")  # the photos show open hands
        assert int(driver.find_element(By.ID, "trial-count").text) >= 1
        first_pathways = driver.find_element(By.ID, "pathways").get_attribute("innerHTML")
        assert first_pathways.count("<td") == 27
        # a held ArrowLeft: the left forearm (reward); then a held ArrowRight (punishment)
        ActionChains(driver).key_down(Keys.ARROW_LEFT).pause(0.8).key_up(Keys.ARROW_LEFT).perform()
        time.sleep(1.0)
        ActionChains(driver).key_down(Keys.ARROW_RIGHT).pause(0.5).key_up(Keys.ARROW_RIGHT).perform()
        assert wait(lambda: driver.find_element(By.ID, "pathways").get_attribute("innerHTML") != first_pathways, 30)
        # the heat map's shades: blue for a positive value, red for a negative one (td's values)
        assert js("return pathwayColour(0.5, 1.0)") == "rgb(155, 155, 255)"
        assert js("return pathwayColour(-0.5, 1.0)") == "rgb(255, 155, 155)"
        assert js("return pathwayColour(0.0, 1.0)") == "rgb(255, 255, 255)"
        driver.find_element(By.ID, "show-rules").click()
        assert len(driver.find_elements(By.CSS_SELECTOR, "#pathways td.rule")) == 9
        screenshot = tmp_path / "play.png"
        driver.save_screenshot(str(screenshot))
        if os.environ.get("RPS_SCREENSHOT"):
            shutil.copy(screenshot, os.environ["RPS_SCREENSHOT"])
        # teach me your hand, from the photo source: 4 moves x (1 s countdown + 1 s of frames), then the model
        driver.find_element(By.ID, "teach").click()
        assert wait(lambda: "held-out accuracy" in driver.find_element(By.ID, "teach-result").text, 90), \
            driver.find_element(By.ID, "teach-result").text  # fmt: skip
        assert driver.find_element(By.ID, "teach-prompt").text == "now using your hand"
        assert list(out.glob("taught_model_*.npz"))
    except Exception as exc:  # noqa: BLE001 - raised below, with the session's output
        failure = exc
    finally:
        if driver is not None:
            driver.quit()
        if session.poll() is None:  # Ctrl-C, as a person ends it
            os.killpg(session.pid, signal.SIGINT)
        printed, _ = session.communicate(timeout=120)
    if failure is not None:
        raise AssertionError(f"{failure!r}; the session printed:\n{printed[-3000:]}") from failure
    assert session.returncode == 130, printed[-3000:]  # Ctrl-C: ended as its end does, then 128 + SIGINT
    assert "interrupted at t = " in printed and (out / "summary.json").is_file()
    assert (out / "report" / "report.html").is_file()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trials"] >= 1 and 0 < summary["minutes"] < 10
    bag = read_bag(out / "bag", [topics.SKIN_LEFT_FOREARM, topics.SKIN_RIGHT_FOREARM, topics.REWARD])
    left, right = bag.messages[topics.SKIN_LEFT_FOREARM], bag.messages[topics.SKIN_RIGHT_FOREARM]
    assert len(left) >= 30 and len(right) >= 15  # 50 Hz while held: 0.8 s and 0.5 s
    rewards = [(t, m.data) for t, m in bag.messages[topics.REWARD]]
    t_right = right[0][0]
    assert sum(r for t, r in rewards if t < t_right) > 0.5  # the left forearm's touch: a reward
    assert sum(r for t, r in rewards if t >= t_right) < -0.3  # the right forearm's: a punishment
    assert "gesture model now" in (out / "logs" / "gesture.log").read_text()
