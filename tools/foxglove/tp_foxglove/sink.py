"""LCM events into a Foxglove context: one JSON channel per LCM channel plus the 3D scene.

The same writer feeds an MCAP file (export) and the live WebSocket server (server): the context
decides where the messages go. Live, a channel is decoded only while some sink subscribes to it
(Channel.has_sinks), and `max_rate_hz` keeps at most that many messages a second per channel and
publisher (lcm_json.publisher_field).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import foxglove
from foxglove import channels as fc

from . import lcm_json
from .scene import Scene


@dataclass
class ChannelCount:
    type_name: str
    logged: int = 0
    dropped_rate: int = 0   # left out by max_rate_hz
    other_type: int = 0     # messages of another type than the channel's first (left out)


@dataclass
class Writer:
    context: foxglove.Context
    decoder: lcm_json.Decoder
    scene: Scene | None = None
    max_rate_hz: float = 0.0           # 0: every message
    only_when_subscribed: bool = False  # live: skip channels no client subscribes to
    counts: dict[str, ChannelCount] = field(default_factory=dict)
    _channels: dict[str, foxglove.Channel] = field(default_factory=dict)
    _next_ns: dict[tuple[str, str], int] = field(default_factory=dict)
    _next_scene_ns: dict[str, int] = field(default_factory=dict)
    _tf: object = None
    _entities: object = None

    def __post_init__(self) -> None:
        if self.scene is not None:
            self._tf = fc.FrameTransformsChannel(Scene.TF_TOPIC, context=self.context)
            self._entities = fc.SceneUpdateChannel(Scene.SCENE_TOPIC, context=self.context)

    def _channel(self, topic: str, cls: type) -> foxglove.Channel:
        ch = self._channels.get(topic)
        if ch is None:
            name = lcm_json.type_name(cls)
            schema = foxglove.Schema(name=name, encoding="jsonschema",
                                     data=json.dumps(lcm_json.json_schema(cls)).encode())
            ch = foxglove.Channel(topic, schema=schema, message_encoding="json", context=self.context,
                                  metadata={"lcm_type": name})
            self._channels[topic] = ch
            self.counts[topic] = ChannelCount(name)
        return ch

    def _scene_wanted(self) -> bool:
        return self.scene is not None and (not self.only_when_subscribed or self._tf.has_sinks()
                                           or self._entities.has_sinks())

    def _rate_ok(self, key: tuple[str, str], log_time_ns: int) -> bool:
        if log_time_ns < self._next_ns.get(key, 0):
            return False
        self._next_ns[key] = log_time_ns + int(1e9 / self.max_rate_hz)
        return True

    def add(self, channel: str, data: bytes, log_time_ns: int) -> None:
        """Takes one LCM event (raw payload, receive time in ns since the epoch)."""
        cls = self.decoder.types.get(bytes(data[:8]))
        if cls is None:
            self.decoder.unknown[channel] = self.decoder.unknown.get(channel, 0) + 1
            return
        ch = self._channel(channel, cls)
        count = self.counts[channel]
        if count.type_name != lcm_json.type_name(cls):  # one type per channel: the first one seen
            count.other_type += 1
            return
        want_channel = not self.only_when_subscribed or ch.has_sinks()
        # The rate limit holds per publisher where a type names its publisher (TP_HEARTBEAT: ten
        # processes on one channel); that takes a decode first, so only for such types.
        publisher_field = lcm_json.publisher_field(cls)
        if want_channel and self.max_rate_hz > 0 and publisher_field is None:
            want_channel = self._rate_ok((channel, ""), log_time_ns)
            count.dropped_rate += not want_channel
        # A message decoded anyway goes to the scene; otherwise the scene takes each input at most
        # at its own rate (HAPTIC_*_STATE comes at 1 kHz; decoding is the cost).
        want_scene = self._scene_wanted() and self.scene.wants(count.type_name)
        if want_scene and not want_channel:
            want_scene = log_time_ns >= self._next_scene_ns.get(channel, 0)
            if want_scene:
                self._next_scene_ns[channel] = log_time_ns + self.scene.period_ns
        if not (want_channel or want_scene):
            return
        decoded = self.decoder.decode(channel, data)
        if decoded is None:
            return
        _, msg = decoded
        if want_channel and self.max_rate_hz > 0 and publisher_field is not None:
            want_channel = self._rate_ok((channel, str(getattr(msg, publisher_field))), log_time_ns)
            count.dropped_rate += not want_channel
        if want_channel:
            ch.log(json.dumps(lcm_json.to_dict(msg), allow_nan=False).encode(), log_time=log_time_ns)
            count.logged += 1
        if want_scene:
            self.scene.update(count.type_name, msg)
            tf, entities = self.scene.due(log_time_ns)
            if tf is not None:
                self._tf.log(tf, log_time=log_time_ns)
            if entities is not None:
                self._entities.log(entities, log_time=log_time_ns)

    def finish(self, log_time_ns: int) -> None:
        """Logs the final scene (entities with the whole path) at log_time_ns."""
        if self.scene is not None and self._scene_wanted():
            self._tf.log(self.scene.transforms(log_time_ns), log_time=log_time_ns)
            self._entities.log(self.scene.entities(log_time_ns), log_time=log_time_ns)
