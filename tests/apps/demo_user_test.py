#!/usr/bin/python3
"""tarsus-demo driven like a user, under Xvfb, with xdotool (mouse and keys) and
ImageMagick's import (screenshots). The demo's --dump-ui file gives Dear ImGui's own
window rectangles, named widget rectangles and what the panels show; every step below
waits for the state it expects (the demo may run at 2 fps under a sanitizer).

  launch at 1280x720 with an empty config folder: the default layout, every panel inside
  the window, none over another, nothing cut off at the right;
  spawn two spiders by clicking (spawn mode), select one (select mode), switch it to
  wave, select the other: its panel still shows its own tripod;
  save the first one's gait as a file (the prompt starts in the working folder), open it
  for the second; undo; saving over a shipped gait asks first, and "cancel" keeps it;
  six quick Space taps toggle pause six times, a held Space once;
  resize to 1920x1080: the layout re-anchored, still inside and apart;
  drag a panel, quit (ctrl+Q), relaunch: the panel is where it was left.

Usage: demo_user_test.py --demo BIN --png-check BIN --out DIR --assets DIR
"""
import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time

TIMEOUT = 90.0  # seconds to wait for any one state


class Failure(Exception):
    pass


def run(*cmd, check=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise Failure(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
    return r.stdout.strip()


class Demo:
    def __init__(self, args, out, name, extra):
        self.args = args
        self.dump = out / f"{name}-ui.json"
        if self.dump.exists():
            self.dump.unlink()
        env = dict(os.environ, XDG_CONFIG_HOME=str(out / "config"))
        self.log = open(out / f"{name}.log", "w")
        cmd = [args.demo, "--assets", args.assets, "--dump-ui", str(self.dump)] + extra
        self.proc = subprocess.Popen(cmd, cwd=out, env=env, stdout=self.log, stderr=subprocess.STDOUT)
        self.ui = self.wait(lambda u: len(u["windows"]) >= 5, "the first frames")
        self.wid = run("xdotool", "search", "--sync", "--name", "tarsus demo").split()[0]
        run("xdotool", "windowfocus", "--sync", self.wid, check=False)

    def read(self):
        if self.proc.poll() is not None:
            raise Failure(f"tarsus-demo exited with {self.proc.returncode}")
        try:
            return json.loads(self.dump.read_text())
        except (OSError, ValueError):
            return None

    def wait(self, pred, what, timeout=TIMEOUT):
        end = time.time() + timeout
        last = None
        while time.time() < end:
            u = self.read()
            if u is not None:
                last = u
                try:
                    if pred(u):
                        self.ui = u
                        return u
                except (KeyError, IndexError, TypeError):
                    pass
            time.sleep(0.2)
        raise Failure(f"timed out waiting for {what}; last state: "
                      + json.dumps({k: last.get(k) for k in ("selected", "mode", "gait_panel",
                                                             "status", "popups", "log_tail")}
                                   if last else None))

    def item(self, name):
        u = self.wait(lambda u: name in u["items"], f"the widget '{name}'")
        x, y, w, h = u["items"][name]
        return x + w / 2, y + h / 2

    def move(self, x, y):
        run("xdotool", "mousemove", "--window", self.wid, str(int(x)), str(int(y)))
        time.sleep(0.6)  # a few frames: ImGui sees the cursor before the press

    def click(self, x, y):
        self.move(x, y)
        run("xdotool", "click", "1")
        time.sleep(0.4)

    def click_item(self, name):
        self.click(*self.item(name))

    def select(self, cid):
        """Clicks creature `cid` where it is now (select mode)."""
        self.click(*creature_at(self.read(), cid)["screen"])
        self.wait(lambda u: u["selected"] == cid, f"#{cid} selected")

    def prompt(self, item, what):
        """Clicks `item`, waits for the path prompt with its field taking the keyboard."""
        self.click_item(item)
        self.wait(lambda u: any(p["name"] == "file" for p in u["popups"]) and u["text_input"],
                  f"the {what} prompt, its path field focused")
        time.sleep(0.5)

    def hold(self, key, seconds=0.6):
        # ImGui 1.86 polls key state once a frame: a key held over several frames.
        run("xdotool", "keydown", key)
        time.sleep(seconds)
        run("xdotool", "keyup", key)
        time.sleep(0.3)

    def quit(self):
        run("xdotool", "key", "--window", self.wid, "ctrl+q")
        try:
            self.proc.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise Failure("tarsus-demo did not quit on ctrl+Q")
        self.log.close()
        if self.proc.returncode != 0:
            raise Failure(f"tarsus-demo exited with {self.proc.returncode}")

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def check_layout(u, w, h, where):
    """Every panel inside the window, none over another, none cut off at the right."""
    if u["viewport"] != [w, h]:
        raise Failure(f"{where}: viewport {u['viewport']}, expected {[w, h]}")
    wins = [x for x in u["windows"]]
    if len(wins) < 8:
        raise Failure(f"{where}: only {len(wins)} panels open: {[x['name'] for x in wins]}")
    for a in wins:
        if a["x"] < 0 or a["y"] < 0 or a["x"] + a["w"] > w + 0.5 or a["y"] + a["h"] > h + 0.5:
            raise Failure(f"{where}: panel '{a['name']}' at {a['x']},{a['y']} {a['w']}x{a['h']} "
                          f"is not inside {w}x{h}")
        if not a["collapsed"] and a["content_w"] > a["region_w"] + 1.0:
            raise Failure(f"{where}: panel '{a['name']}' is cut off at the right: contents "
                          f"{a['content_w']:.0f} px wide in {a['region_w']:.0f} px")
    for i, a in enumerate(wins):
        for b in wins[i + 1:]:
            if (a["x"] < b["x"] + b["w"] and b["x"] < a["x"] + a["w"] and
                    a["y"] < b["y"] + b["h"] and b["y"] < a["y"] + a["h"]):
                raise Failure(f"{where}: panels '{a['name']}' and '{b['name']}' overlap")
    print(f"{where}: {len(wins)} panels inside {w}x{h}, none overlapping, none cut off")


def screenshot(args, demo, out, name, w, h):
    path = out / f"{name}.png"
    # The whole screen (a GL window's own contents read back black under Xvfb), cut to
    # the demo's window, which sits at the screen's corner (no window manager).
    run("import", "-window", "root", "-crop", f"{w}x{h}+0+0", "+repage", str(path))
    run(args.png_check, str(path), "--size", f"{w}x{h}", "--nonuniform")
    print(f"screenshot {path.name} checked")


def window(u, name):
    for x in u["windows"]:
        if x["name"] == name:
            return x
    raise Failure(f"no panel '{name}' in {[x['name'] for x in u['windows']]}")


def creature_at(u, cid):
    for c in u["creatures"]:
        if c["id"] == cid:
            return c
    raise Failure(f"creature #{cid} not in the dump")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--demo", required=True)
    ap.add_argument("--png-check", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--assets", required=True)
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    tripod = pathlib.Path(args.assets) / "gaits" / "tripod.json"
    tripod_bytes = tripod.read_bytes()

    every_panel = ["--panel", "inspector", "--panel", "obstacles"]
    demo = Demo(args, out, "first", ["--width", "1280", "--height", "720"] + every_panel)
    try:
        demo.wait(lambda u: len(u["windows"]) >= 8, "every panel")
        time.sleep(2.0)  # laid out: ImGui measures a new window's contents in its first frames
        u = demo.read()
        check_layout(u, 1280, 720, "first launch at 1280x720")
        screenshot(args, demo, out, "first-1280x720", 1280, 720)

        # Spawn two spiders by clicking on the ground.
        n0 = u["creature_count"]
        demo.click_item("toolbar/spawn")
        demo.wait(lambda u: u["mode"] == "spawn", "spawn mode")
        cx, cy = u["camera_target_screen"]
        for k, (dx, dy) in enumerate([(-60, 0), (60, 30)]):
            demo.click(cx + dx, cy + dy)
            demo.wait(lambda u, k=k: u["creature_count"] == n0 + k + 1, f"spawned creature {k + 1}")
        first, second = n0, n0 + 1  # ids follow the scene's
        # Select the first (select mode), switch it to wave.
        demo.click_item("toolbar/select")
        demo.wait(lambda u: u["mode"] == "select", "select mode")
        demo.select(first)
        demo.click_item("gait/pattern/wave")
        u = demo.wait(lambda u: u["gait_panel"]["pattern"] == "wave", f"#{first} in wave")
        if u["gait_panel"]["species_pattern"] != "tripod":
            raise Failure("switching one creature changed its species default")
        # The other spider's panel shows its own gait.
        demo.select(second)
        u = demo.read()
        if u["gait_panel"]["pattern"] != "tripod" or creature_at(u, first)["pattern"] != "wave":
            raise Failure(f"#{second}'s panel shows {u['gait_panel']['pattern']}, #{first} walks "
                          f"{creature_at(u, first)['pattern']}: expected tripod and wave")
        print(f"#{first} walks wave, #{second}'s panel shows its own tripod")

        # A goal for #second (goal mode), drawn and kept; the mode goes back to select.
        demo.click_item("toolbar/goal")
        demo.wait(lambda u: u["mode"] == "set goal", "goal mode")
        demo.click(cx, cy + 90)
        demo.wait(lambda u: creature_at(u, second)["goal"], f"a goal for #{second}")
        run("xdotool", "key", "1")
        demo.wait(lambda u: u["mode"] == "select", "select mode again (key 1)")
        # Hover: the creature under the cursor.
        demo.move(*creature_at(demo.read(), first)["screen"])
        demo.wait(lambda u: u["hovered"] == first, f"#{first} hovered")
        print(f"#{second} has a goal; #{first} is highlighted under the cursor")

        # Save #first's gait as a file: the prompt starts in the working folder.
        demo.select(first)
        demo.prompt("gait/save as", "save")
        demo.hold("Return")
        saved = out / "spider-wave.json"
        demo.wait(lambda u: u["gait_panel"]["file"] == str(saved), "the gait saved")
        if '"wave"' not in saved.read_text():
            raise Failure(f"{saved} does not hold the wave pattern")
        print(f"saved {saved.name} in the working folder")

        # Open it for #second, then undo.
        demo.select(second)
        demo.prompt("gait/open", "open")
        # The suggested path is selected: typing replaces it (relative to the working folder).
        run("xdotool", "type", "--delay", "60", saved.name)
        time.sleep(0.5)
        demo.hold("Return")
        demo.wait(lambda u: u["gait_panel"]["pattern"] == "wave" and
                  u["gait_panel"]["file"] == str(saved), f"{saved.name} opened for #{second}")
        run("xdotool", "key", "ctrl+z")
        demo.wait(lambda u: u["gait_panel"]["pattern"] == "tripod", "undo")
        print(f"opened {saved.name} for #{second}, and undone")

        # Saving over a shipped gait asks first; cancel keeps it.
        demo.prompt("gait/save as", "save")
        run("xdotool", "type", "--delay", "40", str(tripod))
        time.sleep(0.5)
        demo.hold("Return")
        demo.wait(lambda u: u["overwrite_prompt"] == str(tripod), "the overwrite question")
        demo.click_item("overwrite/no")
        demo.wait(lambda u: u["overwrite_prompt"] == "", "the question answered")
        if tripod.read_bytes() != tripod_bytes:
            raise Failure(f"{tripod} changed although the overwrite was cancelled")
        print("saving over a shipped asset asked first; cancelled, it is unchanged")

        # Key presses are events: six quick taps, then one held key.
        t0 = demo.read()["pause_toggles"]
        run("xdotool", "key", "--delay", "30", *["space"] * 6)
        demo.wait(lambda u: u["pause_toggles"] == t0 + 6, "six pause toggles")
        run("xdotool", "keydown", "space")
        time.sleep(1.5)
        run("xdotool", "keyup", "space")
        time.sleep(1.0)
        u = demo.wait(lambda u: u["pause_toggles"] >= t0 + 7, "a held space")
        if u["pause_toggles"] != t0 + 7:
            raise Failure(f"a held space toggled pause {u['pause_toggles'] - t0 - 6} times")
        print("six quick taps: six toggles; a held key: one")

        # Orbit the camera down as far as it goes: it stays above the ground.
        demo.move(cx, cy)
        run("xdotool", "mousedown", "3")
        for step in range(1, 9):
            run("xdotool", "mousemove", "--window", demo.wid, str(int(cx)), str(int(cy - 40 * step)))
            time.sleep(0.25)
        run("xdotool", "mouseup", "3")
        time.sleep(1.0)
        u = demo.read()
        if u["camera_ground_y"] is not None and u["camera_eye"][1] <= u["camera_ground_y"]:
            raise Failure(f"the camera went below the ground: eye y {u['camera_eye'][1]:.2f}, "
                          f"ground {u['camera_ground_y']:.2f}")
        print(f"orbited down: the eye stays {u['camera_eye'][1] - (u['camera_ground_y'] or 0):.2f} m "
              "above the ground")

        # Resize: the layout follows.
        run("xdotool", "windowsize", demo.wid, "1920", "1080")
        u = demo.wait(lambda u: u["viewport"] == [1920, 1080] and
                      all(w["x"] + w["w"] <= 1920 for w in u["windows"]) and
                      window(u, "gait")["x"] > 1000, "the resized layout")
        time.sleep(1.0)
        check_layout(demo.read(), 1920, 1080, "after a resize to 1920x1080")
        screenshot(args, demo, out, "resized-1920x1080", 1920, 1080)

        # Move the log panel up by its title bar, then quit.
        log = window(demo.read(), "log")
        demo.move(log["x"] + 60, log["y"] + 8)
        run("xdotool", "mousedown", "1")
        time.sleep(0.4)
        for step in range(1, 6):
            run("xdotool", "mousemove", "--window", demo.wid, str(int(log["x"] + 60)),
                str(int(log["y"] + 8 - 24 * step)))
            time.sleep(0.3)
        run("xdotool", "mouseup", "1")
        demo.wait(lambda u: window(u, "log")["y"] < log["y"] - 60, "the log panel moved")
        time.sleep(1.5)  # the last motion events reach ImGui a frame or two later
        moved = demo.read()
        moved_log = window(moved, "log")
        check_layout(moved, 1920, 1080, "after moving the log panel")
        demo.quit()
    finally:
        demo.kill()

    layout = out / "config" / "tarsus" / "demo-layout.ini"
    if not layout.exists():
        raise Failure(f"no layout kept in {layout}")
    demo = Demo(args, out, "second", ["--width", "1920", "--height", "1080"])
    try:
        demo.wait(lambda u: len(u["windows"]) >= 8, "every panel")
        time.sleep(2.0)
        u = demo.read()
        again = window(u, "log")
        if abs(again["x"] - moved_log["x"]) > 1 or abs(again["y"] - moved_log["y"]) > 1:
            raise Failure(f"relaunched, the log panel is at {again['x']},{again['y']}, "
                          f"left at {moved_log['x']},{moved_log['y']}")
        check_layout(u, 1920, 1080, "relaunched at 1920x1080")
        print(f"relaunched: the log panel kept at {again['x']:.0f},{again['y']:.0f}")
        demo.click_item("toolbar/reset layout")
        u = demo.wait(lambda u: window(u, "log")["y"] > moved_log["y"] + 40, "the reset layout")
        check_layout(u, 1920, 1080, "after reset layout")
        # Record the walk for a second and a half: a .glb in the working folder.
        demo.click_item("toolbar/record")
        demo.wait(lambda u: any("recording to walk-" in l for l in u["log_tail"]),
                  "the recording to start")
        time.sleep(1.5)
        demo.click_item("toolbar/record")
        demo.wait(lambda u: any("saved walk-" in l for l in u["log_tail"]),
                  "the recording to be written")
        glbs = sorted(out.glob("walk-*.glb"))
        if not glbs or glbs[-1].read_bytes()[:4] != b"glTF":
            raise Failure(f"no glTF binary written by the record toggle (found {glbs})")
        print(f"recorded: {glbs[-1].name}, {glbs[-1].stat().st_size} bytes")
        demo.quit()
    finally:
        demo.kill()
    print("tarsus-demo user test: every step passed")


if __name__ == "__main__":
    try:
        main()
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        sys.exit(1)
