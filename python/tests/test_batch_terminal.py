# `featurelines batch` on a terminal: the progress bar with an ETA is drawn on stderr when it is
# a terminal (a pseudo-terminal here), and not at all when it is a pipe or a file.
import os
import pty
import re
import subprocess

import pytest


def make_inputs(cli, d, n):
    d.mkdir()
    for i in range(n):
        subprocess.run([cli, "generate", "cube", "--resolution", "4", "-o", str(d / f"c{i}.ply")],
                       check=True, capture_output=True)


def read_all(fd):
    chunks = []
    while True:
        try:
            data = os.read(fd, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    return b"".join(chunks).decode(errors="replace")


def test_progress_bar_with_eta_on_a_terminal_only(cli, tmp_path):
    make_inputs(cli, tmp_path / "in", 3)
    master, slave = pty.openpty()
    p = subprocess.Popen([cli, "batch", str(tmp_path / "in"), "-o", str(tmp_path / "tty")],
                         stdin=subprocess.DEVNULL, stdout=slave, stderr=slave)
    os.close(slave)
    text = read_all(master)
    os.close(master)
    assert p.wait(timeout=120) == 0, text
    # Drawn before any mesh (no estimate yet), then after each with the remaining time.
    assert re.search(r"featurelines batch \[ {30}\] 0/3 .*ETA --:--", text), text
    for done in (1, 2):
        assert re.search(rf"featurelines batch \[=+ *\] {done}/3 .* elapsed  ETA \d+:\d\d", text), text
    assert "\r\x1b[K" in text  # redrawn in place, erased before each per-input line
    assert text.count("ok     ") == 3 and "3 inputs: 3 ok, 0 failed" in text

    q = subprocess.run([cli, "batch", str(tmp_path / "in"), "-o", str(tmp_path / "pipe")],
                       capture_output=True, text=True)
    assert q.returncode == 0, q.stderr
    assert "ETA" not in q.stderr and "\x1b" not in q.stderr + q.stdout
    assert q.stdout.count("ok     ") == 3
