"""A Foxglove WebSocket client for the benchmark: subscribes to every advertised channel and either
reads everything (fast) or reads one message a second (slow: the server's queue for it fills and
drops). Prints how many messages and bytes it took. Stops after --duration seconds.
usage: python client.py ws://127.0.0.1:8765 [--slow] [--duration 60]   (tp_foxglove on PYTHONPATH)"""
import argparse
import asyncio
import json
import time

from tp_foxglove import wsclient


async def run(url: str, slow: bool, duration: float) -> None:
    end = time.monotonic() + duration
    count = size = 0
    subscribed: set[int] = set()
    async with await wsclient.connect(url, end) as ws:
        async for kind, frame in wsclient.frames(ws, end):
            if kind == "json" and frame.get("op") == "advertise":
                new = [c["id"] for c in frame["channels"] if c["id"] not in subscribed]
                subscribed.update(new)
                if new:
                    await wsclient.subscribe(ws, new, first_id=max(subscribed) + 1000)
            elif kind == "message":
                count += 1
                size += len(frame[2])
                if slow:
                    await asyncio.sleep(1.0)
    print(json.dumps({"client": "slow" if slow else "fast", "channels": len(subscribed),
                      "messages": count, "bytes": size, "duration_s": duration}), flush=True)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("url")
    p.add_argument("--slow", action="store_true")
    p.add_argument("--duration", type=float, default=60.0)
    a = p.parse_args()
    asyncio.run(run(a.url, a.slow, a.duration))


if __name__ == "__main__":
    main()
