"""Drives `robotc repl` on a pseudo-terminal, as a user at a keyboard would: Tab completion
of a skill and an object name, the prompt with the queue length, Up to recall the last
line, Ctrl-C to drop a half-typed line, and history kept in $ROBOTC_HISTORY.

usage: terminal_session.py ROBOTC_BINARY PROGRAM.robo HISTORY_FILE
Exits 0 when every expectation holds; otherwise prints what the terminal showed and exits 1.
"""
import os
import pty
import re
import select
import subprocess
import sys
import time

binary, program, history = sys.argv[1:4]
master, slave = pty.openpty()
env = dict(os.environ, TERM="xterm", ROBOTC_HISTORY=history, NO_COLOR="1")
proc = subprocess.Popen(
    [binary, "repl", program],
    stdin=slave, stdout=slave, stderr=slave, env=env, close_fds=True,
)
os.close(slave)
seen = b""


def read_until(pattern, timeout=20.0):
    """Reads the terminal until `pattern` (a regex over the text without escape codes)."""
    global seen
    deadline = time.time() + timeout
    while time.time() < deadline:
        plain = re.sub(rb"\x1b\[[0-9;?]*[A-Za-z]", b"", seen).decode("utf-8", "replace")
        if re.search(pattern, plain):
            seen = b""
            return plain
        r, _, _ = select.select([master], [], [], 0.2)
        if r:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
    plain = re.sub(rb"\x1b\[[0-9;?]*[A-Za-z]", b"", seen).decode("utf-8", "replace")
    print(f"expected /{pattern}/ on the terminal; it showed:\n{plain}")
    proc.kill()
    sys.exit(1)


def send(keys):
    os.write(master, keys.encode())
    time.sleep(0.15)


read_until(r"robotc \[0\]> ")
# `pic` + Tab completes the skill; `block` + Tab offers the first of the blocks, block1.
send("pic\t")
read_until(r"pick")
send(" block\t")
read_until(r"pick block1")
send("\r")
read_until(r"robotc \[1\]> ")
# Ctrl-C drops a half-typed line without leaving the REPL or touching the queue.
send("undo no")
send("\x03")
read_until(r"robotc \[1\]> ")
# Up recalls the last line; edit it into `queue` by clearing it (Ctrl-U) and typing.
send("\x1b[A")
read_until(r"pick block1")
send("\x15queue\r")
read_until(r"pick block1[\s\S]*robotc \[1\]> ")
send("quit\r")
try:
    proc.wait(timeout=20)
except subprocess.TimeoutExpired:
    proc.kill()
    print("robotc repl did not end after `quit`")
    sys.exit(1)
with open(history, encoding="utf-8") as f:
    lines = [l.strip() for l in f if l.strip() and not l.startswith("#V")]
for want in ("pick block1", "queue", "quit"):
    if want not in lines:
        print(f"history {history} lacks `{want}`: {lines}")
        sys.exit(1)
if "undo no" in lines:
    print("the line cancelled with Ctrl-C went into the history")
    sys.exit(1)
print("ok")
