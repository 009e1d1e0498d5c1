"""The protocol between a parent and the child processes it runs code in: the servers of isolated
FMUs (isolation/client.py and server.py) and the runners of a study (freefloat/study/worker.py).

Both speak over the child's stdin and stdout in length-prefixed pickles (an 8-byte
little-endian length, then the pickle), end themselves when their parent is gone, and are
reported by their exit code when they die. One module holds the three, so that the two
children cannot drift apart in how they frame, when they end or how their end is told.
"""

from __future__ import annotations

import os
import pickle
import signal
import struct
import time
from typing import Any, BinaryIO

HEADER = struct.Struct("<Q")  # the length of the pickle that follows


def frame(obj: object) -> bytes:
    """One message on the wire: its length, then its pickle."""
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    return HEADER.pack(len(data)) + data


def send(stream: BinaryIO, obj: object) -> None:
    """Writes one message and flushes it (the other side waits for it)."""
    stream.write(frame(obj))
    stream.flush()


def receive(stream: BinaryIO) -> Any:
    """The next message; EOFError when the stream ends, at or inside a message (the other side
    closed its end or died)."""
    head = stream.read(HEADER.size)
    if len(head) < HEADER.size:
        raise EOFError
    (n,) = HEADER.unpack(head)
    data = stream.read(n)
    if len(data) < n:
        raise EOFError
    return pickle.loads(data)


def take(buffer: bytearray) -> tuple[bool, Any]:
    """(True, the first message) removed from bytes read so far, or (False, None) while it has
    not arrived whole (for a reader that waits with select and a deadline)."""
    if len(buffer) >= HEADER.size:
        (n,) = HEADER.unpack_from(buffer)
        end = HEADER.size + n
        if len(buffer) >= end:
            message = pickle.loads(buffer[HEADER.size:end])
            del buffer[:end]
            return True, message
    return False, None


def exit_with_parent(parent: int) -> None:
    """Ends this process once its parent is gone (run in a daemon thread): no child outlives
    the process that reads its replies (a master killed mid-run leaves no FMU running, a worker
    closed or killed leaves no runner computing a row nobody will read). Exit code 1."""
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


def describe_exit(code: int) -> str:
    """What a child's exit code (Popen.returncode) says: 'killed by SIGSEGV' for a signal (its
    number where it has no name), 'exit code 3' otherwise."""
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"
