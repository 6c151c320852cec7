"""The forkserver that the experiments' process pools fork their workers from: it imports the
experiments once, and every worker starts with them loaded. Kept apart from
``vastpath.experiments`` so that a command can start the server before that package's own
(about one second) import, and the two imports run side by side."""

import multiprocessing
import multiprocessing.context
import multiprocessing.forkserver

#: what the server imports before it forks any worker
PRELOAD = ["vastpath.experiments"]


def forkserver_context() -> multiprocessing.context.BaseContext:
    """The ``forkserver`` start method, with the server preloading ``PRELOAD``."""
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(PRELOAD)
    return context


def start_worker_server() -> None:
    """Start the server now (it imports in the background; a pool opened later connects to
    it). Starting it again, or a pool starting it, is a no-op once it runs."""
    forkserver_context()
    multiprocessing.forkserver.ensure_running()
