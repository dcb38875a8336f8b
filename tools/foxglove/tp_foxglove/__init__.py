"""tp_foxglove: the project's LCM traffic as Foxglove sees it (MCAP files, live WebSocket server).

Every LCM type of the generated Python package `tp` is decoded generically (lcm_json); the 3D scene
of both sites is built from a few decoded channels (scene). Files and the live server share one
writer (sink). The file format and the protocol come from the official `mcap` and `foxglove-sdk`
packages.
"""
