"""Claims on runs, so that several processes computing one campaign into one folder share it.

A claim is a file ``<folder>/claims/<namespace>/<hash of the run key>`` created exclusively
(``O_CREAT | O_EXCL``), holding the claimant's host name, process id and start time; it is
removed once the run is stored (or has failed). A claim is *stale* when its process is gone:
written on this host by a process that no longer exists (or whose id now names a process
started at another time), or written on another host (claims share work between the
processes of one machine; on a cluster, one process drives the workers).
A stale claim is taken over. At worst two processes compute a run twice; the store keeps
its first record.
"""

from __future__ import annotations

import hashlib
import os
import socket
from pathlib import Path

FOLDER = "claims"


class Claims:
    """The claims of one namespace in ``folder``, taken and released by this process."""

    def __init__(self, folder: str | Path, namespace: str) -> None:
        digest = hashlib.sha256(namespace.encode()).hexdigest()[:16]
        self.folder = Path(folder) / FOLDER / digest
        self.owner = f"{socket.gethostname()} {os.getpid()} {started(os.getpid())}"
        self.held: set[str] = set()

    def _path(self, key: str) -> Path:
        return self.folder / hashlib.sha256(key.encode()).hexdigest()[:32]

    def take(self, key: str) -> bool:
        """Claim ``key``: True when this process now holds it, False when a live one does."""
        path = self._path(key)
        self.folder.mkdir(parents=True, exist_ok=True)
        for _ in range(2):  # a stale claim is moved aside once, then claimed afresh
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                if not self._stale(path):
                    return False
                aside = path.with_name(f"{path.name}.stale.{os.getpid()}")
                try:
                    os.replace(path, aside)  # only one process moves a given file
                except FileNotFoundError:
                    continue
                aside.unlink(missing_ok=True)
                continue
            with os.fdopen(fd, "w") as handle:
                handle.write(self.owner)
            self.held.add(key)
            return True
        return False

    def release(self, keys: list[str]) -> None:
        """Drop this process's claims on ``keys``."""
        for key in keys:
            if key in self.held:
                self._path(key).unlink(missing_ok=True)
                self.held.discard(key)

    @staticmethod
    def _stale(path: Path) -> bool:
        """Whether the claim at ``path`` belongs to no live process of this host."""
        try:
            host, pid, start = [*path.read_text().split(" "), "", ""][:3]
        except FileNotFoundError:
            return False  # released meanwhile: the next attempt creates it
        if not host:
            return False  # being written: live
        if host != socket.gethostname() or not pid.isdigit():
            return True
        try:
            os.kill(int(pid), 0)
        except ProcessLookupError:
            return True
        except PermissionError:
            return False  # another user's live process
        return started(int(pid)) != start


def started(pid: int) -> str:
    """When process ``pid`` started (clock ticks since boot, from ``/proc``), "" where that
    cannot be read, "ended" for a zombie; tells a live claimant from a new process given its
    old id, and from one that has ended but is not yet reaped."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    except OSError:
        return ""
    return "ended" if fields[0] == "Z" else fields[19]
