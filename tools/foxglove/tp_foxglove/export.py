"""tp-log export --mcap: an LCM log (or a tp-log session folder) as an MCAP file.

Every channel of a known LCM type becomes a JSON channel of the same name with the type's JSON
schema (tp.<type>); /tf (foxglove.FrameTransforms) and /scene (foxglove.SceneUpdate) carry the 3D
scene of both sites. Each message's log time is the LCM event's receive time.
usage: python -m tp_foxglove.export SESSION|LOG.lcm --mcap OUT.mcap [--channels REGEX]
"""
from __future__ import annotations

import argparse
import os
import re
import sys

import foxglove
import lcm

from . import common, lcm_json
from .scene import Scene
from .sink import Writer


def log_parts(first: str) -> list[str]:
    """first and the parts after it that exist (log.lcm, log.001.lcm, ...: tp-log record --split-mb)."""
    stem, ext = os.path.splitext(first)
    parts = [first]
    while os.path.isfile(f"{stem}.{len(parts):03d}{ext}"):
        parts.append(f"{stem}.{len(parts):03d}{ext}")
    return parts


def resolve_log(path: str) -> list[str]:
    """The LCM log of a session folder (log.lcm and its parts) or the file itself; SystemExit when missing."""
    if os.path.isdir(path):
        log = os.path.join(path, "log.lcm")
        if not os.path.isfile(log):
            raise SystemExit(f"tp-log export: session folder {path} has no log.lcm")
        return log_parts(log)
    if not os.path.isfile(path):
        raise SystemExit(f"tp-log export: {path}: no such session folder or LCM log file")
    return [path]


def events(parts: list[str]):
    """Every event of the parts in order."""
    for part in parts:
        try:
            log = lcm.EventLog(part, "r")
        except OSError as e:
            raise SystemExit(f"tp-log export: cannot read LCM log {part} ({e})")
        try:
            yield from log
        finally:
            log.close()


def export(log_path: str | list[str], out_path: str, channels: str = ".*", scene: Scene | None = None):
    """Writes out_path; returns the Writer (its counts and the decoder's unknown/failed counts)."""
    try:
        pattern = re.compile(channels)
    except re.error as e:
        raise SystemExit(f"tp-log export: --channels {channels!r} is not a regular expression ({e})")
    parts = [log_path] if isinstance(log_path, str) else log_path
    ctx = foxglove.Context()
    writer = Writer(ctx, lcm_json.Decoder(), scene)
    last_ns = 0
    mcap = foxglove.open_mcap(out_path, allow_overwrite=True, context=ctx)
    try:
        for event in events(parts):
            channel = event.channel
            if not pattern.fullmatch(channel) or lcm_json.SELF_TEST.fullmatch(channel):
                continue
            last_ns = event.timestamp * 1000
            writer.add(event.channel, event.data, last_ns)
        writer.finish(last_ns)
    finally:
        mcap.close()
    return writer


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="tp-log export --mcap", description=__doc__.split("\n")[0])
    p.add_argument("session", help="session folder (with log.lcm) or LCM log file")
    p.add_argument("--mcap", required=True, help="output MCAP file (overwritten)")
    p.add_argument("--channels", default=".*", help="export only channels matching this regex")
    common.add_scene_arguments(p)
    args = p.parse_args(argv)
    log_path = resolve_log(args.session)
    scene = None if args.no_scene else Scene(common.geometry(args), rate_hz=args.scene_rate)
    w = export(log_path, args.mcap, args.channels, scene)
    for topic, c in sorted(w.counts.items()):
        print(f"{topic}  {c.logged} messages  ({c.type_name})")
        if c.other_type:
            print(f"tp-log: warning: {topic}: {c.other_type} messages of another type than "
                  f"{c.type_name} left out", file=sys.stderr)
    for topic, n in sorted(w.decoder.unknown.items()):
        print(f"tp-log: warning: {topic}: {n} messages of an unknown type left out", file=sys.stderr)
    for topic, n in sorted(w.decoder.failed.items()):
        print(f"tp-log: warning: {topic}: {n} messages did not decode", file=sys.stderr)
    if not w.counts:
        print(f"tp-log: nothing exported (no decodable channel matches {args.channels!r})",
              file=sys.stderr)
        return 1
    print(f"wrote {args.mcap}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
