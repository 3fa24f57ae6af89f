"""The processes of a run: started through start(), stopped all together by stop_all() (TERM,
then KILL after about 2 s, by PID), also when the launcher is interrupted."""
import os
import select
import signal
import subprocess
import time

STOP_GRACE_S = 2.0
_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Procs:
    def __init__(self):
        self.started = []  # every Popen, in start order

    def start(self, argv, stdout=None, stderr=None, env=None):
        """Starts argv; stdout and stderr are None (inherited) or paths ("+path": appended).
        Signals wait until the process is recorded, so that none escapes stop_all()."""
        files = [_open(x) for x in (stdout, stderr)]
        old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
        try:
            # The child starts with the signals unblocked (a mask is inherited across exec).
            p = subprocess.Popen(
                argv,
                stdout=files[0],
                stderr=files[1],
                env=env,
                preexec_fn=lambda: signal.pthread_sigmask(signal.SIG_SETMASK, old),
            )
            self.started.append(p)
        finally:
            for f in files:
                if f is not None:
                    f.close()
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        return p

    def stop_all(self):
        """TERM to every process still running, KILL to those alive after STOP_GRACE_S; every
        one reaped."""
        live = [p for p in self.started if p.poll() is None]
        for p in live:
            _signal(p, signal.SIGTERM)
        deadline = time.monotonic() + STOP_GRACE_S
        for p in live:
            try:
                p.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
        for p in live:
            if p.poll() is None:
                _signal(p, signal.SIGKILL)
                p.wait()
        self.started = []


def _open(spec):
    if spec is None:
        return None
    if spec.startswith("+"):
        return open(spec[1:], "ab")
    return open(spec, "wb")


def _signal(p, sig):
    try:
        p.send_signal(sig)
    except ProcessLookupError:
        pass


def wait_until(p, wall_time):
    """Sleeps until wall_time (seconds since 1970) or until process p ends, whichever is first:
    one timed wait on p's pidfd, no polling. True when wall_time came with p still running."""
    fd = os.pidfd_open(p.pid) if p.poll() is None else None
    if fd is None:
        return False
    try:
        while True:
            left = wall_time - time.time()
            if left <= 0:
                return p.poll() is None
            ready, _, _ = select.select([fd], [], [], left)
            if ready:
                return False
    finally:
        os.close(fd)
