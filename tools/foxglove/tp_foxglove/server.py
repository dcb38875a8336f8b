"""tp foxglove: a Foxglove WebSocket server with every LCM channel of the site, decoded, and the 3D
scene (/tf, /scene), for Foxglove or Lichtblick (open ws://HOST:PORT).

A process of its own: it only listens to LCM, so a slow client can never slow a control loop.
Each channel is decoded only while a client subscribes to it, at most --max-rate messages a second
per channel; each client has a bounded queue (--backlog) whose oldest messages are dropped when the
client cannot keep up. With lanes=1 in the URL it also listens on the lanes (tp-spy --lanes): a
lane's port is open only until each of its channels has been advertised and while a client
subscribes to one of them or to the 3D scene, so that the server costs little without clients.
"""
from __future__ import annotations

import argparse
import os
import re
import select
import signal
import subprocess
import sys
import threading
import time

import foxglove
import lcm

from . import common, lcm_json
from .scene import Scene
from .sink import Writer

DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"


def bus_urls(url: str) -> tuple[str, dict[str, str]]:
    """The plain LCM URL of the base port (our options lanes= and filter= removed), and each
    lane's channel -> URL when lanes=1."""
    base = re.sub(r"[?&](lanes|filter)=[^&]*", "", url)
    if "?" not in base and "&" in base:
        base = base.replace("&", "?", 1)
    if not re.search(r"[?&]lanes=(1|true)(&|$)", url):
        return base, {}
    try:
        out = subprocess.run(["tp-spy", "--lanes", "--lcm-url", url], capture_output=True,
                             text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        raise SystemExit(f"tp foxglove: cannot list the lanes of {url} with tp-spy --lanes ({e}); "
                         "run through tools/tp, which builds tp-spy and puts it on PATH")
    return base, dict(line.split()[:2] for line in out.splitlines() if line.strip())


class Subscriptions(foxglove.websocket.ServerListener):
    """The topics clients subscribe to (called from the server's thread)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._count: dict[str, int] = {}

    def on_subscribe(self, client, channel) -> None:
        with self._lock:
            self._count[channel.topic] = self._count.get(channel.topic, 0) + 1

    def on_unsubscribe(self, client, channel) -> None:
        with self._lock:
            self._count[channel.topic] = max(0, self._count.get(channel.topic, 0) - 1)

    def topics(self) -> set[str]:
        with self._lock:
            return {t for t, n in self._count.items() if n > 0}


class Ports:
    """The LCM ports the server listens on: the base port always; a lane's port until each of its
    channels has been seen once (so it is advertised), and while a client wants one of them or the
    3D scene (built from several lanes' channels)."""

    def __init__(self, base: str, lanes: dict[str, str], on_message) -> None:
        self.lanes = lanes
        self.on_message = on_message
        self.seen: set[str] = set()
        self.open: dict[str, lcm.LCM] = {}
        self.base = base
        self._open(base)

    def _open(self, url: str) -> None:
        try:
            bus = lcm.LCM(url)
        except (RuntimeError, OSError) as e:
            raise SystemExit(f"tp foxglove: cannot open LCM on {url} ({e})")

        def handler(channel: str, data: bytes) -> None:
            self.seen.add(channel)
            self.on_message(channel, data)

        bus.subscribe(".*", handler)
        self.open[url] = bus

    def update(self, wanted: set[str], scene_wanted: bool) -> None:
        """Opens and closes the lanes' ports for what is wanted now."""
        need = {self.base}
        for channel, url in self.lanes.items():
            if scene_wanted or channel in wanted or channel not in self.seen:
                need.add(url)
        for url in need - self.open.keys():
            self._open(url)
        for url in self.open.keys() - need:
            del self.open[url]  # the last reference: LCM closes its socket


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="tp foxglove", description=__doc__.split("\n")[0])
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1; 0.0.0.0 for other machines)")
    p.add_argument("--port", type=int, default=8765,
                   help="WebSocket port (default 8765, Foxglove's; 0: any free port)")
    p.add_argument("--lcm-url", default=os.environ.get("TP_LCM_URL") or DEFAULT_URL,
                   help="LCM URL (default $TP_LCM_URL, else " + DEFAULT_URL + ")")
    p.add_argument("--max-rate", type=float, default=50.0,
                   help="messages per second at most per channel (0: all; default 50)")
    p.add_argument("--backlog", type=int, default=256,
                   help="messages queued per client before the oldest are dropped (default 256)")
    p.add_argument("--duration", type=float, default=0.0, help="exit after this many seconds (0: never)")
    common.add_scene_arguments(p)
    args = p.parse_args(argv)
    if not 0 <= args.port < 65536:
        raise SystemExit(f"tp foxglove: --port {args.port}: not a port (0..65535)")
    if args.max_rate < 0 or args.backlog < 1:
        raise SystemExit("tp foxglove: --max-rate must be >= 0 and --backlog >= 1")

    ctx = foxglove.Context()
    scene = None if args.no_scene else Scene(common.geometry(args), rate_hz=args.scene_rate)
    writer = Writer(ctx, lcm_json.Decoder(), scene, max_rate_hz=args.max_rate,
                    only_when_subscribed=True)

    def on_message(channel: str, data: bytes) -> None:
        if not lcm_json.SELF_TEST.fullmatch(channel):
            writer.add(channel, data, time.time_ns())

    base, lanes = bus_urls(args.lcm_url)
    ports = Ports(base, lanes, on_message)
    subscriptions = Subscriptions()
    try:
        server = foxglove.start_server(name="tp", host=args.host, port=args.port, context=ctx,
                                       message_backlog_size=args.backlog,
                                       server_listener=subscriptions)
    except Exception as e:  # the SDK raises its own error type, e.g. for a port in use
        raise SystemExit(f"tp foxglove: cannot listen on {args.host}:{args.port} ({e}); "
                         "choose another --port")
    print(f"tp foxglove: ws://{args.host}:{server.port} serving {args.lcm_url} "
          f"(the base port and {len(set(lanes.values()))} lane port(s)); open it in Foxglove or Lichtblick", file=sys.stderr, flush=True)

    stop = False

    def on_signal(*_):
        nonlocal stop
        stop = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    start = time.monotonic()
    end = start + args.duration if args.duration > 0 else None
    scene_topics = {Scene.TF_TOPIC, Scene.SCENE_TOPIC}
    while not stop and (end is None or time.monotonic() < end):
        wanted = subscriptions.topics()
        ports.update(wanted, scene is not None and bool(wanted & scene_topics))
        fds = {b.fileno(): b for b in ports.open.values()}
        ready, _, _ = select.select(list(fds), [], [], 0.1)
        for fd in ready:
            fds[fd].handle_timeout(0)
    server.stop()
    cpu, wall = sum(os.times()[:2]), time.monotonic() - start
    sent = sum(c.logged for c in writer.counts.values())
    print(f"tp foxglove: stopped after {wall:.1f} s: {sent} messages logged, CPU {cpu:.1f} s "
          f"({100 * cpu / max(wall, 1e-9):.0f} % of a core)", file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
