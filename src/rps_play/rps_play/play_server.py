"""The play page's web server: aiohttp on its own thread and event loop, one WebSocket per tab.

Routes: ``/`` the page, ``/static/<file>`` its script and style, ``/ws`` the live WebSocket,
``/api/state`` the game state as JSON, ``/robot_hand/<move>.png`` the robot's move drawn as a hand.
Over the WebSocket the server sends JSON (``{"type": "state" | "rules" | "taught" | ...}``) and the
camera view as binary JPEG frames; the page sends JSON (touches, teaching) and, when it lends its
own webcam, binary JPEG frames.  What the messages do is the ``PlayHandlers``' business (the node).
"""

from __future__ import annotations

import asyncio
import json
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from aiohttp import WSMsgType, web

WEB_DIR = Path(str(resources.files("rps_play") / "web"))
MAX_MESSAGE = 4 * 1024 * 1024  # bytes: a webcam JPEG frame is far under this
SEND_QUEUE = 16  # messages waiting for a slow tab before older ones are dropped (a view, not a record)


class PortInUseError(OSError):
    """The port cannot be listened on; the message names it."""


@dataclass
class PlayHandlers:
    """What the server calls (from its own thread)."""

    state: Callable[[], dict]
    on_message: Callable[[dict], dict | None]  # a JSON message from a tab; a reply for that tab, or None
    on_frame: Callable[[bytes], None] = lambda data: None  # a JPEG frame from a tab's webcam
    robot_hand: Callable[[str], bytes | None] = lambda move: None  # PNG of a move, None if no such move
    on_connect: Callable[[], list[dict]] = lambda: []  # what a new tab is sent first
    on_disconnect: Callable[[int], None] = lambda remaining: None


@dataclass
class _Client:
    ws: web.WebSocketResponse
    queue: asyncio.Queue = field(default_factory=lambda: asyncio.Queue(SEND_QUEUE))


class PlayServer:
    """Serves the page at http://HOST:PORT/ until :meth:`stop`."""

    def __init__(self, handlers: PlayHandlers, host: str = "127.0.0.1", port: int = 8080) -> None:
        self.handlers = handlers
        self.host, self.port = host, port
        self.clients: list[_Client] = []
        self.loop = asyncio.new_event_loop()
        self._thread: threading.Thread | None = None
        self._runner: web.AppRunner | None = None
        self.frames_sent = 0
        self.frames_received = 0

    # ------------------------------------------------------------------ life
    def start(self) -> None:
        """Listen (PortInUseError when the port is taken) and serve from a background thread."""
        ready: dict = {}
        started = threading.Event()

        def run() -> None:
            asyncio.set_event_loop(self.loop)
            try:
                self.loop.run_until_complete(self._start())
            except OSError as exc:
                ready["error"] = exc
                started.set()
                return
            started.set()
            self.loop.run_forever()

        self._thread = threading.Thread(target=run, name="play-page", daemon=True)
        self._thread.start()
        started.wait(10)
        if "error" in ready:
            raise PortInUseError(f"port {self.port} on {self.host} cannot be listened on ({ready['error'].strerror})")

    async def _start(self) -> None:
        app = web.Application(client_max_size=MAX_MESSAGE)
        app.add_routes([web.get("/", self._index), web.get("/ws", self._ws), web.get("/api/state", self._state),
                        web.get("/robot_hand/{move}.png", self._robot_hand),
                        web.static("/static", WEB_DIR)])  # fmt: skip
        self._runner = web.AppRunner(app, access_log=None)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.host, self.port)
        await site.start()
        if self.port == 0:  # an ephemeral port (tests): the one chosen
            self.port = site._server.sockets[0].getsockname()[1]

    def stop(self) -> None:
        """Close every tab and stop listening."""
        if self._thread is None or not self.loop.is_running():
            return

        async def shutdown() -> None:
            for client in list(self.clients):
                await client.ws.close()
            if self._runner is not None:
                await self._runner.cleanup()

        asyncio.run_coroutine_threadsafe(shutdown(), self.loop).result(5)
        self.loop.call_soon_threadsafe(self.loop.stop)
        self._thread.join(5)

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    # ------------------------------------------------------------------ sending (any thread)
    def broadcast(self, message: dict | bytes) -> None:
        """Send JSON (a dict) or a binary frame to every open tab; a tab that is behind loses its
        oldest waiting frame, never a JSON message."""
        if not self.loop.is_running():
            return
        self.loop.call_soon_threadsafe(self._enqueue, message)

    def _enqueue(self, message: dict | bytes) -> None:
        for client in self.clients:
            if client.queue.full():
                if not isinstance(message, bytes):
                    _drop_a_frame(client.queue)
                else:
                    continue
            if not client.queue.full():
                client.queue.put_nowait(message)

    # ------------------------------------------------------------------ routes
    async def _index(self, request: web.Request) -> web.Response:
        return web.FileResponse(WEB_DIR / "index.html")

    async def _state(self, request: web.Request) -> web.Response:
        return web.json_response(self.handlers.state())

    async def _robot_hand(self, request: web.Request) -> web.Response:
        png = self.handlers.robot_hand(request.match_info["move"])
        if png is None:
            raise web.HTTPNotFound(text=f"no move {request.match_info['move']!r}")
        return web.Response(body=png, content_type="image/png", headers={"Cache-Control": "max-age=3600"})

    async def _ws(self, request: web.Request) -> web.WebSocketResponse:
        ws = web.WebSocketResponse(max_msg_size=MAX_MESSAGE, heartbeat=10.0)
        await ws.prepare(request)
        client = _Client(ws)
        self.clients.append(client)
        sender = asyncio.ensure_future(self._send_loop(client))
        try:
            for message in self.handlers.on_connect():
                await ws.send_json(message)
            async for msg in ws:
                if msg.type == WSMsgType.TEXT:
                    await self._on_text(client, msg.data)
                elif msg.type == WSMsgType.BINARY:
                    self.frames_received += 1
                    self.handlers.on_frame(msg.data)
        finally:
            sender.cancel()
            self.clients.remove(client)
            self.handlers.on_disconnect(len(self.clients))
        return ws

    async def _on_text(self, client: _Client, text: str) -> None:
        try:
            message = json.loads(text)
        except ValueError:
            message = {"type": None, "not_json": text[:60]}  # the handler refuses (and counts) it
        if not isinstance(message, dict):
            message = {"type": None, "not_an_object": message}
        try:
            reply = await self.loop.run_in_executor(None, self.handlers.on_message, message)
        except (ValueError, TypeError, KeyError) as exc:
            reply = {"type": "error", "error": f"{type(exc).__name__}: {exc}"}
        if reply is not None:
            await client.ws.send_json(reply)

    async def _send_loop(self, client: _Client) -> None:
        while True:
            message = await client.queue.get()
            if client.ws.closed:
                return
            try:
                if isinstance(message, bytes):
                    await client.ws.send_bytes(message)
                    self.frames_sent += 1
                else:
                    await client.ws.send_json(message)
            except (ConnectionError, RuntimeError):
                return


def _drop_a_frame(queue: asyncio.Queue) -> None:
    """Take the oldest binary frame out of a full queue (JSON messages stay, in order)."""
    items = []
    while not queue.empty():
        items.append(queue.get_nowait())
    for k, item in enumerate(items):
        if isinstance(item, bytes):
            del items[k]
            break
    for item in items:
        queue.put_nowait(item)
