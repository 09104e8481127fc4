#!/usr/bin/env python3
"""Decode every message of every channel of a vbi MCAP recording.

Usage: python3 tests/python/decode_all.py PATH [--require TOPIC]...

Uses only the official `mcap` and `mcap-protobuf-support` packages: each
channel's protobuf class is built from the FileDescriptorSet in its schema
record by `mcap_protobuf.decoder.DecoderFactory`, exactly as a third-party
tool (Foxglove, a notebook) would. Prints one line per topic:

    <topic> <schema> <message count>

and checks, for every message, that it decodes, that the decoded type is the
channel's schema, and that re-encoding it gives back the same bytes (so no
field was lost or unknown to the schema).

`--require TOPIC` (repeatable) also fails the check when TOPIC is not in the
recording, e.g. `--require /scene --require /tf` for a run with the Foxglove
3-D scene (foxglove.SceneUpdate, foxglove.FrameTransforms: decoded the same
way, from the descriptors the recording embeds).

Exit status: 0 all channels decoded and none is empty; 1 a channel failed, is
empty or a required topic is missing; 2 usage or unreadable file; 3 the Python
packages are missing.
"""

import sys
from collections import Counter

try:
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory
except ImportError as error:  # pragma: no cover - depends on the machine
    print(
        f"missing Python packages ({error}); "
        "run: pip install -r tests/python/requirements.txt",
        file=sys.stderr,
    )
    sys.exit(3)


def main(argv):
    args = argv[1:]
    required = []
    while "--require" in args:
        i = args.index("--require")
        if i + 1 >= len(args):
            args = []
            break
        required.append(args[i + 1])
        del args[i : i + 2]
    if len(args) != 1:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    path = args[0]
    factory = DecoderFactory()
    counts = Counter()
    failures = {}  # channel id -> first error message
    decoders = {}  # channel id -> decode function
    channels = {}  # channel id -> (topic, schema name)
    try:
        with open(path, "rb") as stream:
            reader = make_reader(stream)
            summary = reader.get_summary()
            if summary is not None:
                for channel in summary.channels.values():
                    schema = summary.schemas.get(channel.schema_id)
                    channels[channel.id] = (
                        channel.topic,
                        schema.name if schema else "",
                    )
            for schema, channel, message in reader.iter_messages():
                channels.setdefault(
                    channel.id, (channel.topic, schema.name if schema else "")
                )
                if channel.id in failures:
                    continue
                try:
                    decode = decoders.get(channel.id)
                    if decode is None:
                        decode = factory.decoder_for(channel.message_encoding, schema)
                        if decode is None:
                            raise ValueError(
                                f"no protobuf decoder for message encoding "
                                f"{channel.message_encoding!r}, schema encoding "
                                f"{schema.encoding if schema else None!r}"
                            )
                        decoders[channel.id] = decode
                    decoded = decode(message.data)
                    full_name = decoded.DESCRIPTOR.full_name
                    if full_name != schema.name:
                        raise ValueError(f"decoded as {full_name}, schema is {schema.name}")
                    if decoded.SerializeToString(deterministic=True) != message.data:
                        raise ValueError(
                            f"message {message.sequence} does not re-encode to the same bytes"
                        )
                    counts[channel.id] += 1
                except Exception as error:  # noqa: BLE001 - report per channel
                    failures[channel.id] = f"{type(error).__name__}: {error}"
    except Exception as error:  # noqa: BLE001 - a broken file is a usage error
        print(f"cannot read {path}: {type(error).__name__}: {error}", file=sys.stderr)
        return 2

    if not channels:
        print(f"{path}: no channels", file=sys.stderr)
        return 1
    status = 0
    for channel_id, (topic, schema_name) in sorted(channels.items(), key=lambda c: c[1][0]):
        print(f"{topic} {schema_name} {counts[channel_id]}")
        if channel_id in failures:
            print(f"FAILED {topic}: {failures[channel_id]}", file=sys.stderr)
            status = 1
        elif counts[channel_id] == 0:
            print(f"EMPTY {topic}: no messages", file=sys.stderr)
            status = 1
    present = {topic for topic, _ in channels.values()}
    for topic in required:
        if topic not in present:
            print(f"MISSING {topic}: required but not in the recording", file=sys.stderr)
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
