"""A meshcat "window" that records a scene in-process instead of sending it to a server.

meshcat's :class:`~meshcat.Visualizer` talks to a window that ``send``\\ s each command; the stock
window forwards it over ZeroMQ to a ``meshcat-server`` subprocess that keeps the scene tree and,
asked ``get_scene``, packs it into a static HTML page. :class:`SceneRecorder` keeps the same tree
itself (same msgpack bytes, same semantics as ``meshcat.servers.zmqserver``), so a scene is built
in a plain Python process: no subprocess, no port, nothing to clean up. Re-exported by
:mod:`mwnav.viz.scene`, whose drawing functions fill it.
"""

from __future__ import annotations

import warnings

import umsgpack

with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq loop
    warnings.simplefilter("ignore", DeprecationWarning)
    from meshcat import Visualizer
    from meshcat.servers.tree import SceneTree, find_node

__all__ = ["SceneRecorder"]


class SceneRecorder:
    """A meshcat window that records the scene instead of sending it to a server.

    It applies each command to a scene tree exactly as ``meshcat-server`` does (the last object,
    transform and animation per path win; properties accumulate; ``delete`` drops a subtree), so
    :meth:`commands` is what the server's ``get_scene`` would pack into its static HTML.

    Examples
    --------
    >>> import meshcat.geometry as g
    >>> rec = SceneRecorder()
    >>> vis = rec.visualizer()
    >>> vis["box"].set_object(g.Box([1, 1, 1]))
    >>> rec.object_paths()
    ['/meshcat/box']
    """

    def __init__(self) -> None:
        self.tree = SceneTree()
        self.log: list[tuple[str, str, bytes]] = []
        self.web_url = None

    def visualizer(self) -> Visualizer:
        """A meshcat Visualizer (at ``/meshcat``) that draws into this recorder."""
        return Visualizer(window=self)

    def send(self, command) -> None:
        """Record one meshcat command (the window interface used by ``Visualizer``)."""
        data = command.lower()
        self.record(data["type"], data["path"], umsgpack.packb(data))

    def record(self, kind: str, path: str, packed: bytes) -> None:
        """Apply a packed command to the tree (what ``ZMQWebSocketBridge.handle_zmq`` does)."""
        self.log.append((kind, path, packed))
        parts = [p for p in path.split("/") if p]
        node = find_node(self.tree, parts) if kind != "delete" else None
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        elif kind == "delete":
            if parts:
                parent = find_node(self.tree, parts[:-1])
                parent.pop(parts[-1], None)
            else:
                self.tree = SceneTree()
        else:
            raise ValueError(f"SceneRecorder cannot record a {kind!r} command")

    def _walk(self):
        stack = [("", self.tree)]
        while stack:
            path, node = stack.pop(0)
            yield path, node
            stack[0:0] = [(f"{path}/{name}", child) for name, child in node.items()]

    def commands(self) -> list[bytes]:
        """The packed commands that rebuild the scene, in tree order, animations last.

        The server emits each node's animation with its node, which puts the root's animation
        first; the browser then binds tracks to nodes that do not exist yet. Animations last
        avoids that.
        """
        out, animations = [], []
        for _, node in self._walk():
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                animations.append(node.animation)
        return out + animations

    def object_paths(self) -> list[str]:
        """Paths that hold an object, in tree order."""
        return [path for path, node in self._walk() if node.object is not None]

    def decoded(self) -> list[dict]:
        """:meth:`commands` unpacked (for tests and curiosity)."""
        return [umsgpack.unpackb(c) for c in self.commands()]

    def close(self) -> None:
        """Nothing to close: there is no server."""
