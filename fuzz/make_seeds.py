#!/usr/bin/env python3
"""Writes the seed corpus of the `mcap` and `flatten` targets from one
recording of vbi (`python3 make_seeds.py RECORDING.mcap`): small files, the
schemas' source info stripped, a few messages per channel, in three layouts
(chunked with a summary, unchunked, no summary), and every message's payload
as a `flatten` seed (first byte: the message type's index in
`targets.rs::MESSAGE_TYPES`). The `config` seeds are the shipped configs."""

import sys
from pathlib import Path

from google.protobuf import descriptor_pb2
from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer

TYPES = [
    "vbi.RunSummary", "vbi.VehicleState", "vbi.WheelContacts", "vbi.DeckProbes",
    "vbi.ModalState", "vbi.MidspanDeflection", "vbi.SolverIterations",
    "foxglove.FrameTransform", "foxglove.SceneUpdate",
]
KEEP = {"/run/summary", "/bridge/midspan", "/tf", "/vehicles/0/state"}


def stripped(data: bytes) -> bytes:
    fds = descriptor_pb2.FileDescriptorSet.FromString(data)
    for f in fds.file:
        f.ClearField("source_code_info")
    return fds.SerializeToString()


def main(src: str) -> None:
    here = Path(__file__).parent / "seeds"
    with open(src, "rb") as f:
        messages = [(s, c, m) for s, c, m in make_reader(f).iter_messages()]
    kept, per_channel = [], {}
    for s, c, m in messages:
        if c.topic in KEEP and per_channel.get(c.topic, 0) < 2:
            per_channel[c.topic] = per_channel.get(c.topic, 0) + 1
            kept.append((s, c, m))
    for name, chunked, summary in [
        ("chunked", True, True),
        ("unchunked", False, True),
        ("no-summary", True, False),
    ]:
        out = here / "mcap" / f"{name}.mcap"
        with open(out, "wb") as f:
            w = Writer(
                f,
                use_chunking=chunked,
                compression=CompressionType.NONE,
                use_summary_offsets=summary,
                use_statistics=summary,
                index_types=IndexType.ALL if summary else IndexType.NONE,
                repeat_channels=summary,
                repeat_schemas=summary,
            )
            w.start(profile="", library="vbi-fuzz-seed")
            schemas, channels = {}, {}
            for s, c, m in kept:
                if s.id not in schemas:
                    schemas[s.id] = w.register_schema(s.name, s.encoding, stripped(s.data))
                if c.id not in channels:
                    channels[c.id] = w.register_channel(
                        c.topic, c.message_encoding, schemas[s.id]
                    )
                w.add_message(channels[c.id], m.log_time, m.data, m.publish_time)
            w.add_metadata("vbi.run", {"program": "vbi", "dt": "0.001"})
            w.finish()
        print(out, out.stat().st_size)
    for i, (s, c, m) in enumerate(kept):
        if s.name in TYPES:
            out = here / "flatten" / f"{s.name.split('.')[1]}-{i}.bin"
            out.write_bytes(bytes([TYPES.index(s.name)]) + m.data)


if __name__ == "__main__":
    main(sys.argv[1])
