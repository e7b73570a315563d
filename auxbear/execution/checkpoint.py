"""Crash-safe collection of results: completed batches on disk, a lock, resume.

HDF5 has no journal, so a file being written when the process dies may be unreadable. The
parent therefore never writes the results file while cases run. It collects results in
``<out>.parts/``:

- ``manifest.json``: the identity (hash) of the study that owns the directory;
- ``batch-NNNNNN-<sha256>.h5``: completed cases, each batch written as ``.tmp`` and renamed
  into place when closed, so a batch that exists is complete; its name carries the hash of
  its bytes, so a batch damaged since (a bad disk, a copy cut short) is found on resume and
  its cases computed again instead of trusted. A batch is compact, because the
  parent shares the machine with the workers: one string dataset ``records`` (a JSON object
  per case: name and attributes) and, for cases with a history, ``histories/<case>/...``;
  the documented per-case layout is written once, when the final file is assembled;
- ``<out>.lock`` (beside the output): an ``flock`` held while running; the kernel releases
  it when the process dies, however it dies.

Killed at any moment, a run loses at most the cases not yet in a batch. A write that fails
(a full disk, a file-size limit) ends the run with one line (``WriteFailed``) and keeps
every completed batch; ``--resume`` finishes once there is space. ``--resume`` reads
the batches, skips their cases, and finishes; the final file is assembled from the batches
(in case order) into ``<out>.partial`` and renamed into place, then the parts are removed.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from auxbear.errors import StudyError
from auxbear.store.guarded import (
    WRITE_ERRORS,
    ReadError,
    WriteError,
    check_readable,
    reason_of,
    write_guarded,
)
from auxbear.store.runfile import LIBVER, CaseRecord

# A batch holds at most FLUSH_CASES cases, or what completed within FLUSH_SECONDS: the most
# a kill can lose. AUXBEAR_BATCH_CASES overrides the first (the crash tests use 1).
FLUSH_CASES = int(os.environ.get("AUXBEAR_BATCH_CASES", "64"))
FLUSH_SECONDS = 2.0
FLUSH_BYTES = 256 * 2**20  # histories pending in the parent: at most this much memory


class WriteFailed(StudyError):
    """Writing a batch or the final file failed (disk full, file-size limit, I/O error);
    completed batches are kept for ``--resume``."""


def _batch_number(path: Path) -> int:
    return int(path.stem.split("-")[1])


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(2**20), b""):
            h.update(block)
    return h.hexdigest()[:16]


def require_folder(out: Path) -> Path:
    """``out`` once the folder it goes in exists."""
    if not out.parent.exists():
        raise StudyError(f"{out.parent}: output directory does not exist; create it")
    return out


def output_identity(out: Path) -> str | None:
    """The study an existing output was written by. A file that does not read in full
    (each chunk's checksum is checked) is refused in one line: --resume can neither tell
    whose it is nor call it complete."""
    try:
        check_readable(out, full=True)
        with h5py.File(out, "r") as h5:
            identity = h5.attrs.get("identity")
    except (ReadError, *READ_ERRORS) as e:
        why = e.reason if isinstance(e, ReadError) else reason_of(e)
        raise StudyError(
            f"{out}: exists but does not read as a results file ({why}); it cannot be "
            "resumed (use another -o, or --force to overwrite it)"
        ) from None
    return identity if isinstance(identity, str) else None


def output_action(out: Path, identity: str, *, resume: bool, force: bool) -> str:
    """What a run of the study ``identity`` will do with ``out``, decided without writing:
    ``"new"``, ``"overwrite"`` (--force) or ``"resume"`` (an interrupted run's batches; whose
    they are ``ResultSink`` checks as it opens them). Raises ``AlreadyComplete``, or the
    ``StudyError`` that refuses the run: an existing output without --force or --resume,
    leftover batches without --resume, a file --resume cannot continue."""
    out = require_folder(Path(out))
    parts = out.with_name(out.name + ".parts")
    if force:
        return "overwrite" if out.exists() or parts.exists() else "new"
    if out.exists() and not parts.exists():
        if resume and output_identity(out) == identity:
            raise AlreadyComplete(out)
        if resume:
            raise StudyError(
                f"{out}: exists and was written by a different study definition; "
                "it cannot be resumed (use another -o, or --force to overwrite)"
            )
        raise StudyError(f"{out}: output exists; choose another -o, --resume, or --force")
    if parts.exists():
        if not resume:
            raise StudyError(
                f"{out}: an interrupted run left {parts.name}; pass --resume to finish it or "
                "--force to start over"
            )
        return "resume"
    return "new"


class ResultSink:
    """Owns ``<out>``'s lock and parts directory for one run (or map)."""

    def __init__(
        self,
        out: Path,
        identity: str,
        *,
        resume: bool,
        force: bool,
    ):
        self.out = Path(out)
        self.identity = identity
        require_folder(self.out)  # before the lock file is made there
        self.parts = self.out.with_name(self.out.name + ".parts")
        self.partial = self.out.with_name(self.out.name + ".partial")
        self._lock(self.out.with_name(self.out.name + ".lock"))
        self.created = not self.parts.exists() or force  # this run made the parts folder
        try:
            self._prepare(resume, force)
        except BaseException:  # refused (or already complete): leave no lock behind
            self.lock_file.close()
            Path(self.lock_file.name).unlink(missing_ok=True)
            raise
        self.pending: list = []
        self.pending_bytes = 0
        self.failed = False  # a write failed: keep what is on disk, write nothing more
        self.last_flush = time.monotonic()
        self.notes = self.check_batches() if resume else []  # damaged batches, removed
        # the next batch's number: after the highest (a removed batch leaves a gap)
        self.n_batches = 1 + max((_batch_number(b) for b in self.batch_files()), default=-1)

    # --- set-up -----------------------------------------------------------------------
    def _lock(self, path: Path) -> None:
        try:
            self.lock_file = open(path, "a+")  # noqa: SIM115 - held for the sink's lifetime
        except OSError as e:
            raise StudyError(f"{path}: cannot create the lock file ({e})") from None
        try:
            fcntl.flock(self.lock_file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.lock_file.seek(0)
            holder = self.lock_file.read().strip() or "another process"
            self.lock_file.close()
            raise StudyError(
                f"{self.out}: another auxbear run ({holder}) is writing this output; wait for "
                "it or choose another -o"
            ) from None
        self.lock_file.seek(0)
        self.lock_file.truncate()
        self.lock_file.write(f"pid {os.getpid()}")
        self.lock_file.flush()

    def _prepare(self, resume: bool, force: bool) -> None:
        manifest = self.parts / "manifest.json"
        action = output_action(self.out, self.identity, resume=resume, force=force)
        if action == "overwrite":
            shutil.rmtree(self.parts, ignore_errors=True)
            self.partial.unlink(missing_ok=True)
        elif action == "resume":
            try:
                owner = json.loads(manifest.read_text())["identity"]
            except (OSError, ValueError, KeyError, TypeError):
                owner = None
            if owner is None and manifest.exists():
                # A damaged manifest: each batch names its study too. Rewrite it from them
                # if they are all this study's; otherwise refuse, naming the file.
                owners = {self._batch_identity(b) for b in self.batch_files()}
                if owners <= {self.identity}:
                    manifest.unlink()
                    owner = self.identity
                else:
                    raise StudyError(
                        f"{manifest}: damaged (not the JSON auxbear wrote) and its batches do "
                        "not show which study they belong to; use --force to start over"
                    )
            # A run killed between creating the folder and writing its manifest left no
            # batch either (batches come after the manifest): nothing to protect.
            unclaimed = not manifest.exists() and not self.batch_files()
            if owner != self.identity and not unclaimed:
                raise StudyError(
                    f"{self.out}: the interrupted run in {self.parts.name} belongs to a different "
                    "study definition; it cannot be resumed (use --force to start over)"
                )
        self.parts.mkdir(exist_ok=True)
        if not manifest.exists():
            tmp = manifest.with_suffix(".tmp")
            tmp.write_text(json.dumps({"identity": self.identity}))
            os.replace(tmp, manifest)
        for stale in self.parts.glob("*.tmp"):
            stale.unlink()  # a batch that was being written when the run died

    @staticmethod
    def _batch_identity(path: Path) -> str | None:
        """The study a batch belongs to; None where it does not say, or cannot: a batch
        whose bytes changed (its identity too may have), or that does not read."""
        parts = path.stem.split("-")
        if len(parts) == 3 and _digest(path) != parts[2]:
            return None
        try:
            check_readable(path)
            with h5py.File(path, "r") as h5:
                identity = h5.attrs.get("identity")
        except (ReadError, *READ_ERRORS):
            return None
        return identity if isinstance(identity, str) else None

    # --- batches --------------------------------------------------------------------------
    def batch_files(self) -> list[Path]:
        return sorted(self.parts.glob("batch-*.h5"))

    def done(self) -> dict[str, dict]:
        """Cases already in completed batches: name -> attributes (metrics etc.)."""
        return {rec["name"]: rec["attrs"] for _, rec in self._records()}

    def check_batches(self) -> list[str]:
        """Remove batches whose bytes no longer match the hash in their name, or that do not
        read; their cases run again. Returns one line per batch removed. A batch named
        without a hash (written before names carried one) is read in full, in a child
        process first (``guarded.check_readable``): its contents are all that can show
        damage."""
        removed = []
        for path in self.batch_files():
            parts = path.stem.split("-")  # batch-NNNNNN-<hash>; before hashes: batch-NNNNNN
            problem = None
            if len(parts) == 3 and _digest(path) != parts[2]:
                problem = "its bytes changed since it was written"
            elif len(parts) != 3:
                try:
                    check_readable(path)
                    _read_batch(path)
                except ReadError as e:
                    problem = f"it does not read ({e.reason})"
                except READ_ERRORS as e:
                    problem = f"it does not read ({reason_of(e)})"
            if problem:
                path.unlink()
                removed.append(f"{path.name} was damaged ({problem}); its cases run again")
        return removed

    def _records(self):
        for path in self.batch_files():
            with h5py.File(path, "r") as h5:
                rows = h5["records"].asstr()[()]
            for row in rows:
                yield path, json.loads(row)

    def add(self, record: CaseRecord) -> None:
        self.pending.append(record)
        self.pending_bytes += sum(np.asarray(v).nbytes for v in record.arrays.values())
        if (
            len(self.pending) >= FLUSH_CASES
            or self.pending_bytes >= FLUSH_BYTES
            or time.monotonic() - self.last_flush >= FLUSH_SECONDS
        ):
            self.flush()

    def flush(self) -> None:
        if not self.pending or self.failed:
            return
        tmp = self.parts / f"batch-{self.n_batches:06d}.h5.tmp"
        rows = [
            json.dumps({"name": r.name, "attrs": r.attrs}, default=_plain) for r in self.pending
        ]
        pending = self.pending

        def write():
            with h5py.File(tmp, "w") as h5:
                h5.attrs["identity"] = self.identity
                h5.create_dataset("records", data=rows, dtype=h5py.string_dtype())
                for r in pending:
                    if r.arrays:
                        g = h5.create_group(f"histories/{r.name}")
                        for key, value in r.arrays.items():
                            g.create_dataset(key, data=value)

        need = self.pending_bytes + sum(map(len, rows)) + 4096 * len(rows) + 2**16
        try:
            write_guarded(tmp, need, write)
        except WriteError as e:
            self.failed = True
            tmp.unlink(missing_ok=True)
            kept = len(self.done())
            raise WriteFailed(
                f"{self.parts}: writing a batch failed: {e.reason}. {kept} completed cases "
                "are kept there; free space (or raise the limit) and rerun with --resume"
            ) from None
        os.replace(tmp, self.parts / f"batch-{self.n_batches:06d}-{_digest(tmp)}.h5")
        self.n_batches += 1
        self.pending = []
        self.pending_bytes = 0
        self.last_flush = time.monotonic()

    # --- the end -----------------------------------------------------------------------------
    def finish(self, assemble: Callable[[h5py.File, list], None], root_attrs: dict) -> Path:
        """Assemble the batches into the final file: ``assemble(h5, records)`` gets every
        case as a ``CaseRecord`` in study order, whose history loads only when asked for."""
        self.flush()
        batches = self.batch_files()

        def write():
            files = {p: h5py.File(p, "r") for p in batches}
            try:
                records = [
                    CaseRecord(rec["name"], rec["attrs"], _History(files[path], rec["name"]))
                    for path, rec in self._records()
                ]
                records.sort(key=lambda r: r.index)
                with h5py.File(self.partial, "w", libver=LIBVER) as h5:
                    for key, value in root_attrs.items():
                        h5.attrs[key] = value
                    h5.attrs["identity"] = self.identity
                    assemble(h5, records)
            finally:
                for f in files.values():
                    f.close()

        # the file holds what the batches hold, compressed, plus each case's description
        need = sum(p.stat().st_size for p in batches) + 2**20
        try:
            write_guarded(self.partial, need, write)
        except WriteError as e:
            self.partial.unlink(missing_ok=True)
            raise WriteFailed(
                f"{self.out}: writing the results file failed: {e.reason}. All "
                f"{len(self.done())} cases are kept in {self.parts}; free space (or raise the "
                "limit) and rerun with --resume"
            ) from None
        os.replace(self.partial, self.out)
        shutil.rmtree(self.parts, ignore_errors=True)
        Path(self.lock_file.name).unlink(missing_ok=True)
        return self.out

    def close(self) -> None:
        """Keep completed work on the way out (Ctrl-C, errors): write what is pending. A run
        that stops before its first batch (a cluster it cannot reach) leaves nothing behind."""
        try:
            self.flush()
        finally:
            self.lock_file.close()
            if self.created and self.parts.exists() and not self.batch_files():
                shutil.rmtree(self.parts, ignore_errors=True)
                Path(self.lock_file.name).unlink(missing_ok=True)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()
        return False


# what reading a damaged batch or output raises: h5py's errors, JSON or text that does not
# decode (ValueError), records of the wrong shape (KeyError, TypeError), ...
READ_ERRORS = (*WRITE_ERRORS, KeyError, ValueError, TypeError, AttributeError, IndexError,
               MemoryError)  # fmt: skip


def _read_batch(path: Path) -> None:
    """Read all of a batch, raising what a damaged one raises: every record (a JSON object
    with a name and attributes) and every history, which must belong to a record and hold
    the four histories every case has, of one length."""
    from auxbear.store.runfile import HISTORY

    with h5py.File(path, "r") as h5:
        names = set()
        for row in h5["records"].asstr()[()]:
            rec = json.loads(row)
            if not isinstance(rec.get("name"), str) or not isinstance(rec.get("attrs"), dict):
                raise ValueError("a record without a name and attributes")
            int(rec["attrs"]["index"])
            names.add(rec["name"])
        for name, group in h5.get("histories", {}).items():
            if name not in names or not set(HISTORY) <= set(group):
                raise ValueError(f"histories/{name}: not a case's histories")
            rows = {len(group[key][()]) for key in group}
            if len(rows) != 1:
                raise ValueError(f"histories/{name}: histories of different lengths")


def _plain(value):
    """JSON for the numpy scalars an attribute dict may hold."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot store {type(value).__name__} in a batch record")


class _History:
    """A case's history in a batch file, read only when the final file is assembled
    (``write_record`` indexes it like the dict of arrays it stands for)."""

    def __init__(self, h5: h5py.File, name: str):
        self.group = h5.get(f"histories/{name}")

    def __bool__(self) -> bool:
        return self.group is not None

    def __getitem__(self, key: str) -> np.ndarray:
        return self.group[key][()]

    def __contains__(self, key: str) -> bool:
        return self.group is not None and key in self.group


class AlreadyComplete(Exception):
    """``--resume`` on an output that a finished run of the same study already wrote."""

    def __init__(self, path: Path):
        super().__init__(f"{path}: already complete; nothing to resume")
        self.path = path
