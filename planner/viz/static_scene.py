"""A meshcat scene recorded in this process and written as one self-contained HTML page.

meshcat 0.3.2 exports a static page by asking its server (a child process on 127.0.0.1) for
the scene it has been sent. :class:`StaticScene` is a meshcat window that keeps the scene
itself instead: each command is packed as meshcat's server receives it (msgpack) and stored in
a tree of scene paths with the server's rules (an object replaces the node's object and
properties; a property is appended; a transform or an animation replaces the last one; a
delete removes the subtree). :meth:`StaticScene.html` writes the page: meshcat's own viewer
script (shipped inside the package) and one inlined command per stored item, in the tree's
order. No process, port or network is used.
"""

from __future__ import annotations

import base64
from pathlib import Path

__all__ = ["StaticScene"]


class _Node:
    """One scene path: its object, properties, transform, animation and children (in order)."""

    __slots__ = ("object", "properties", "transform", "animation", "children")

    def __init__(self):
        self.object = None
        self.properties: list = []
        self.transform = None
        self.animation = None
        self.children: dict[str, _Node] = {}

    def find(self, parts: list) -> _Node:
        node = self
        for part in parts:
            node = node.children.setdefault(part, _Node())
        return node

    def walk(self):
        yield self
        for child in self.children.values():
            yield from child.walk()


class StaticScene:
    """A meshcat window (``meshcat.Visualizer(window=StaticScene())``) that records the scene.

    Only the commands that draw are supported (objects, transforms, properties, animations,
    deletes); meshcat's live-only calls (``open``, ``url``, ``wait``, images) need a server.
    """

    def __init__(self):
        self._root = _Node()

    def send(self, command) -> None:
        """Store one meshcat command (as ``meshcat.Visualizer`` passes it)."""
        import umsgpack

        data = command.lower()
        kind, parts = data["type"], [p for p in data["path"].split("/") if p]
        packed = umsgpack.packb(data)
        if kind == "delete":
            if parts:
                self._root.find(parts[:-1]).children.pop(parts[-1], None)
            else:
                self._root = _Node()
            return
        node = self._root.find(parts)
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_animation":
            node.animation = packed
        else:
            raise ValueError(f"a static scene cannot record meshcat's {kind!r} command")

    def _blobs(self):
        for node in self._root.walk():
            if node.object is not None:
                yield node.object
            yield from node.properties
            for blob in (node.transform, node.animation):
                if blob is not None:
                    yield blob

    def html(self) -> str:
        """The self-contained page: meshcat's viewer and the recorded scene, applied in order."""
        import meshcat

        viewer = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
        commands = "".join(
            'fetch("data:application/octet-binary;base64,' + base64.b64encode(blob).decode("ascii") + '")'
            ".then(r => r.arrayBuffer()).then(b => viewer.handle_command_bytearray(new Uint8Array(b)));\n"
            for blob in self._blobs())
        return ("<!DOCTYPE html>\n<html>\n<head><meta charset=utf-8><title>MeshCat</title></head>\n<body>\n"
                '<div id="meshcat-pane"></div>\n'
                f"<script>\n{viewer}\n</script>\n"
                '<script>\nvar viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));\n'
                f"{commands}</script>\n"
                "<style>body {margin: 0;} #meshcat-pane {width: 100vw; height: 100vh; overflow: hidden;}</style>\n"
                '<script id="embedded-json"></script>\n</body>\n</html>\n')
