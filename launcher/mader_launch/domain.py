"""A DDS domain of the run's own in [10, 229], held by an flock on its lock file for as long as
the run lasts, so that runs started side by side on one machine never see each other's
messages. The lock folder is $MADER_DOMAIN_LOCKS (default ${TMPDIR:-/tmp}/mader-dds-domains);
a domain D is held by an flock on D.lock there (flock(1) and fcntl.flock take the same lock)."""
import fcntl
import os

FIRST, COUNT = 10, 220


class DomainError(RuntimeError):
    """Every domain is taken, or the lock folder cannot be made."""


def lock_dir():
    default = os.path.join(os.environ.get("TMPDIR") or "/tmp", "mader-dds-domains")
    return os.environ.get("MADER_DOMAIN_LOCKS") or default


class Domain:
    """The first free domain from a start drawn from `start` (default: this PID); held until
    release() (or until the process ends)."""

    def __init__(self, start=None, folder=None):
        folder = folder or lock_dir()
        start = os.getpid() if start is None else start
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError:
            raise DomainError("the lock folder cannot be made") from None
        for k in range(COUNT):
            d = (start + k) % COUNT + FIRST
            fd = os.open(os.path.join(folder, f"{d}.lock"), os.O_WRONLY | os.O_CREAT | os.O_APPEND)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            self.domain, self._fd = d, fd
            return
        raise DomainError("every DDS domain in [10, 229] is taken by another run")

    def release(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
