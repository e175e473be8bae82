"""Remove Snakemake's lock of a working directory when no Snakemake runs there any more.

A study killed hard (``kill -9``, a lost session, a power cut) leaves its lock in
``.snakemake/locks``, and the next ``snakemake`` refuses to start ("Directory cannot be
locked") until ``snakemake --unlock``. ``make study`` runs this first, so that running the
same command again resumes the study: the lock goes only if no live process whose command
line names snakemake has that directory as its working directory (Linux ``/proc``; elsewhere
the lock is left alone), and Snakemake's ``rerun-incomplete`` (profiles/default) then redoes
the jobs that were cut off.

    python workflow/unlock_if_stale.py [directory]
"""
from __future__ import annotations

import os
import sys
from pathlib import Path


def snakemake_running_in(directory: Path) -> bool | None:
    """Whether a live process running snakemake has ``directory`` as its working directory
    (``None`` if this system has no ``/proc`` to tell)."""
    proc = Path("/proc")
    if not (proc / "self" / "cmdline").exists():
        return None
    target = directory.resolve()
    for entry in proc.iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().split(b"\0")
            cwd = (entry / "cwd").resolve()
        except OSError:  # gone, or not ours to read
            continue
        if cwd == target and any(b"snakemake" in part for part in cmdline):
            return True
    return False


def unlock_if_stale(directory: Path) -> bool:
    """Remove the lock files of ``directory`` if they are stale; returns whether it did."""
    locks = sorted((directory / ".snakemake" / "locks").glob("*.lock"))
    if not locks or snakemake_running_in(directory) is not False:
        return False
    for lock in locks:
        lock.unlink(missing_ok=True)
    print(f"removed the stale Snakemake lock of {directory.resolve()} (no Snakemake runs there); resuming",
          file=sys.stderr)
    return True


if __name__ == "__main__":
    unlock_if_stale(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
