"""A minimal Foxglove WebSocket client for the tests and the benchmark (not for users: they use
Foxglove or Lichtblick)."""
from __future__ import annotations

import asyncio
import json
import struct
import time
from collections.abc import AsyncIterator
from typing import Any

import websockets

SUBPROTOCOL = "foxglove.sdk.v1"   # the SDK's name for the Foxglove WebSocket protocol


async def connect(url: str, deadline: float):
    """Connects, retrying until time.monotonic() passes `deadline` (the server may be starting)."""
    while True:
        try:
            return await websockets.connect(url, subprotocols=[SUBPROTOCOL], max_size=None)
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.5)


async def frames(ws, deadline: float) -> AsyncIterator[tuple[str, Any]]:
    """Yields ("json", dict) for each text frame and ("message", (subscription_id, log_time_ns,
    payload)) for each message-data frame, until time.monotonic() passes `deadline`."""
    while time.monotonic() < deadline:
        try:
            raw = await asyncio.wait_for(ws.recv(), timeout=1.0)
        except asyncio.TimeoutError:
            continue
        if isinstance(raw, str):
            yield "json", json.loads(raw)
        elif raw and raw[0] == 1:   # opcode 1: message data
            sub_id, t_ns = struct.unpack_from("<IQ", raw, 1)
            yield "message", (sub_id, t_ns, raw[13:])


async def subscribe(ws, channel_ids: list[int], first_id: int) -> list[int]:
    """Subscribes to the channels; returns the subscription ids (first_id, first_id + 1, ...)."""
    ids = list(range(first_id, first_id + len(channel_ids)))
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": i, "channelId": c} for i, c in zip(ids, channel_ids)]}))
    return ids
