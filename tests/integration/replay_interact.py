#!/usr/bin/env python3
"""Drives the replay page in headless chromium (tests/integration/replay_browser.sh).

  replay_interact.py CHROMIUM PAGE.html HOME

Talks to chromium over --remote-debugging-pipe (the DevTools protocol as NUL-terminated JSON on
file descriptors 3 and 4; standard library only, no network) and checks what a user does:
clicking a collision jumps to its time, and so do a closest pair and an agent's arrival; the
arrow key steps one sample; play at 4x advances the time by about 4x the wall time and pause
stops it; a new #t= jumps; dragging the 3-D view changes it; and #errors stays empty. Chromium
runs in a session of its own with HOME as its home, and is ended (its whole process group) on
every exit. Exit 0 when every check passes, 1 otherwise.
"""
import json
import os
import signal
import subprocess
import sys
import time

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--no-default-browser-check", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-extensions",
         "--disable-default-apps", "--disable-breakpad", "--disable-dev-shm-usage",
         "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE localhost", "--hide-scrollbars",
         "--force-device-scale-factor=1", "--window-size=1320,1200", "--remote-debugging-pipe"]


class Browser:
    def __init__(self, chromium, url, home):
        to_child_r, self.to_child = os.pipe()
        self.from_child, from_child_w = os.pipe()

        def fds():  # in the child: the pipe ends at 3 and 4, open across exec
            r, w = os.dup(to_child_r), os.dup(from_child_w)  # above 4 whatever they were
            os.dup2(r, 3)
            os.dup2(w, 4)
            os.set_inheritable(3, True)
            os.set_inheritable(4, True)

        env = dict(os.environ, HOME=home, XDG_CONFIG_HOME=home + "/.config",
                   XDG_CACHE_HOME=home + "/.cache")
        with open(os.path.join(home, "chromium-interact.err"), "ab") as err:
            self.proc = subprocess.Popen(
                [chromium] + FLAGS + ["--user-data-dir=" + home + "/profile-interact", url],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err,
                # fds() makes 3 and 4 (inheritable); os.pipe's own descriptors close on exec.
                preexec_fn=fds, close_fds=False, start_new_session=True, env=env)
        os.close(to_child_r)
        os.close(from_child_w)
        self.buf = b""
        self.next_id = 0
        self.session = None

    def close(self):
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.proc.wait()

    def send(self, method, params=None, session=True, timeout=30.0):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self.to_child, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            while b"\0" in self.buf:
                raw, self.buf = self.buf.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self.next_id:
                    if "error" in reply:
                        raise RuntimeError("%s: %s" % (method, reply["error"]))
                    return reply.get("result", {})
            if time.time() > deadline:
                raise RuntimeError("%s: no reply in %g s" % (method, timeout))
            chunk = os.read(self.from_child, 1 << 16)
            if not chunk:
                raise RuntimeError("chromium closed the pipe")
            self.buf += chunk

    def attach(self):
        deadline = time.time() + 30
        while time.time() < deadline:
            pages = [t for t in self.send("Target.getTargets", session=False)["targetInfos"]
                     if t["type"] == "page"]
            if pages:
                self.session = self.send("Target.attachToTarget",
                                         {"targetId": pages[0]["targetId"], "flatten": True},
                                         session=False)["sessionId"]
                return
            time.sleep(0.1)
        raise RuntimeError("no page target")

    def js(self, expression):
        r = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                           "awaitPromise": True})
        if "exceptionDetails" in r:
            raise RuntimeError("%s: %s" % (expression, r["exceptionDetails"]))
        return r["result"].get("value")


def main(argv):
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    chromium, page, home = argv[1:]
    failures = []

    def check(ok, what):
        print(("ok: " if ok else "FAILED: ") + what)
        if not ok:
            failures.append(what)

    b = Browser(chromium, "file://" + os.path.abspath(page) + "#t=2", home)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(130))
    try:
        b.attach()
        deadline = time.time() + 30
        while b.js("document.body && document.body.getAttribute('data-ready')") != "1":
            if time.time() > deadline:
                raise RuntimeError("the page did not finish loading")
            time.sleep(0.1)
        now = lambda: float(b.js("document.getElementById('time').getAttribute('data-t')"))
        text = lambda: b.js("document.getElementById('time').textContent")
        check(abs(now() - 2.0) < 1e-9 and text() == "t = 2.00 s", "#t=2 opens at 2 s: %s" % text())

        want = float(b.js("document.querySelector('.collision').getAttribute('data-time')"))
        b.js("document.querySelector('.collision').click()")
        check(abs(now() - want) < 1e-9, "a click on the collision jumps to %g s: %g" % (want, now()))

        closest = b.js("JSON.parse(document.getElementById('replay-data').textContent)"
                       ".marks.closest_agent_obstacle.time")
        b.js("document.querySelectorAll('#closest .jump')[2].click()")
        check(abs(now() - closest) < 1e-9,
              "a click on the closest agent-obstacle pair jumps to %g s: %g" % (closest, now()))

        arrival = b.js("JSON.parse(document.getElementById('replay-data').textContent)"
                       ".report.agents[2].arrival_time")
        b.js("document.querySelector('.agent[data-id=\"2\"]').click()")
        check(abs(now() - arrival) < 1e-9, "a click on agent 2 jumps to its arrival %g s: %g"
              % (arrival, now()))

        b.js("location.hash = '#t=4.0'")
        time.sleep(0.2)
        check(abs(now() - 4.0) < 1e-9, "a new #t=4.0 jumps to 4 s: %g" % now())
        b.js("window.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowRight'}))")
        check(abs(now() - 4.05) < 1e-9, "the right arrow steps one sample, to 4.05 s: %g" % now())
        b.js("window.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowLeft'}))")
        check(abs(now() - 4.0) < 1e-9, "the left arrow steps back, to 4 s: %g" % now())

        # 2 s of play at 4x from t = 0 (to about 8 s of the 10 s window): at most 4x the wall
        # time the driver saw (the page counts frame to frame), more than 2x (so not 1x or 2x).
        b.js("document.getElementById('speed').value = '4'")
        b.js("location.hash = '#t=0'")
        time.sleep(0.2)
        t0, w0 = now(), time.time()
        b.js("document.getElementById('play').click()")
        time.sleep(2.0)
        b.js("document.getElementById('pause').click()")
        t1, w1 = now(), time.time()
        rate = (t1 - t0) / (w1 - w0)
        check(2.0 < rate <= 4.0 + 1e-6, "play at 4x: %.3f simulation s per wall s" % rate)
        time.sleep(0.3)
        check(now() == t1, "pause holds the time at %g s: %g" % (t1, now()))

        before = b.js("document.getElementById('view3d').toDataURL()")
        b.js("(function () { var c = document.getElementById('view3d'), r = c.getBoundingClientRect();"
             " var at = function (type, x) { return new MouseEvent(type, {clientX: r.left + x,"
             " clientY: r.top + 300, bubbles: true}); };"
             " c.dispatchEvent(at('mousedown', 300)); window.dispatchEvent(at('mousemove', 380));"
             " window.dispatchEvent(at('mouseup', 380)); })()")
        after = b.js("document.getElementById('view3d').toDataURL()")
        check(before != after, "dragging the 3-D view turns it")

        errors = b.js("document.getElementById('errors').textContent")
        check(errors == "", "no script error: %r" % errors)
    except RuntimeError as e:
        failures.append(str(e))
        print("FAILED: " + str(e))
    finally:
        b.close()
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
