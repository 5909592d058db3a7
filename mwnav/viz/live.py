"""A live meshcat view: a real ``meshcat-server``, started privately or joined, always shut down.

:class:`LiveScene` is the alternative to the offline pages of :mod:`mwnav.viz.html` for when a
server is wanted (a scene that updates while you work). :meth:`LiveScene.close` or the ``with``
block shuts down any server it started; :func:`running_meshcat_servers` lets tests check that
nothing was left behind.
"""

from __future__ import annotations

import os
import warnings
import weakref

import zmq

with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq loop
    warnings.simplefilter("ignore", DeprecationWarning)
    from meshcat import Visualizer
    from meshcat.visualizer import ViewerWindow

from mwnav.viz.scene import MissionAnimation, SceneRecorder, draw_mission, draw_world

__all__ = ["LiveScene", "MeshcatUnavailable", "running_meshcat_servers"]


def running_meshcat_servers() -> list[int]:
    """Process ids of running meshcat servers (``meshcat-server`` or ``meshcat.servers.zmqserver``).

    Reads ``/proc`` (Linux); returns an empty list where there is none.
    """
    pids = []
    try:
        entries = os.listdir("/proc")
    except OSError:
        return pids
    for entry in entries:
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ")
        except OSError:
            continue
        if b"meshcat.servers.zmqserver" in cmd or b"meshcat-server" in cmd:
            pids.append(int(entry))
    return sorted(pids)


class MeshcatUnavailable(RuntimeError):
    """No meshcat server could be started or reached."""


class _LiveWindow(ViewerWindow):
    """meshcat's window with timeouts and a ``close`` that really ends the server it started."""

    def __init__(self, zmq_url: str | None, timeout: float) -> None:
        self._timeout_ms = int(timeout * 1000)
        self.server_proc = None
        self.zmq_socket = None
        try:
            super().__init__(zmq_url=zmq_url, start_server=zmq_url is None, server_args=[])
        except zmq.Again as err:
            self.close()
            raise MeshcatUnavailable(
                f"no meshcat server answered at {zmq_url} within {timeout} s; start one with "
                "`meshcat-server`, or use LiveScene() without zmq_url to start a private one"
            ) from err
        except BaseException:
            self.close()
            raise

    def connect_zmq(self) -> None:
        if self.zmq_socket is not None:
            self.zmq_socket.close(linger=0)
        self.zmq_socket = self.context.socket(zmq.REQ)
        self.zmq_socket.setsockopt(zmq.RCVTIMEO, self._timeout_ms)
        self.zmq_socket.setsockopt(zmq.SNDTIMEO, self._timeout_ms)
        self.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.zmq_socket.connect(self.zmq_url)

    def send_packed(self, kind: str, path: str, packed: bytes) -> None:
        self.zmq_socket.send_multipart([kind.encode(), path.encode(), packed])
        self.zmq_socket.recv()

    def close(self) -> None:
        if self.zmq_socket is not None:
            self.zmq_socket.close(linger=0)
            self.zmq_socket = None
        proc, self.server_proc = self.server_proc, None
        if proc is not None and proc.poll() is None:
            proc.kill()
        if proc is not None:
            proc.wait(timeout=10)
            for stream in (proc.stdout, proc.stderr):
                if stream is not None:
                    stream.close()


class LiveScene:
    """A live meshcat view: starts (or connects to) a server; :meth:`close` always ends it.

    Parameters
    ----------
    zmq_url : str, optional
        An already running server to draw into (it is left running). None starts a private
        ``meshcat-server`` subprocess, killed on :meth:`close`, on leaving ``with``, on garbage
        collection and at interpreter exit.
    timeout : float
        Seconds to wait for the server's replies.

    Examples
    --------
    ::

        with LiveScene() as scene:          # starts a meshcat-server subprocess
            scene.draw_mission(result)
            display(scene.jupyter_cell())   # live iframe; or scene.static_html()
        # the server is gone here
    """

    def __init__(self, *, zmq_url: str | None = None, timeout: float = 10.0) -> None:
        self._window = _LiveWindow(zmq_url, timeout)
        self.vis = Visualizer(window=self._window)
        self._finalizer = weakref.finalize(self, self._window.close)

    @property
    def url(self) -> str:
        """The viewer's web address."""
        return self._window.web_url

    @property
    def server_pid(self) -> int | None:
        """The pid of the server this scene started (None when connected to another one)."""
        proc = self._window.server_proc
        return None if proc is None else proc.pid

    @property
    def closed(self) -> bool:
        return not self._finalizer.alive

    def _check(self) -> None:
        if self.closed:
            raise RuntimeError("this LiveScene is closed; open a new one")

    def draw_world(self, world, **kwargs) -> None:
        """:func:`draw_world` into the live view."""
        self._check()
        draw_world(self.vis, world, **kwargs)

    def draw_mission(self, result, **kwargs) -> MissionAnimation:
        """:func:`draw_mission` into the live view."""
        self._check()
        return draw_mission(self.vis, result, **kwargs)

    def replay(self, recorder: SceneRecorder) -> None:
        """Send every command a :class:`SceneRecorder` recorded, byte for byte."""
        self._check()
        for kind, path, packed in recorder.log:
            self._window.send_packed(kind, path, packed)

    def static_html(self) -> str:
        """The server's own static HTML snapshot of the scene (``get_scene``)."""
        self._check()
        return self.vis.static_html()

    def jupyter_cell(self, height: int = 500):
        """An IPython display object: an iframe on the live viewer."""
        self._check()
        return self.vis.jupyter_cell(height=height)

    def close(self) -> None:
        """Close the connection and kill the server this scene started (idempotent)."""
        self._finalizer()

    def __enter__(self) -> LiveScene:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self.closed else self.url
        return f"LiveScene({state})"
