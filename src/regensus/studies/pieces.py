"""Finished realizations saved as they finish, so an interrupted Monte Carlo run continues.

A :class:`RealizationStore` is a directory::

    manifest.json          what run the pieces belong to (its identity and SHA-256)
    run-1/manifest.json    seed and realizations of the first Monte Carlo run of the request
    run-1/r000017.npy      realization 17's result, written atomically as it finished

Realization ``r`` always draws its road from ``SeedSequence(seed).spawn(N)[r]``, and a
result is saved with ``numpy.save`` (floats exactly), so a run continued from its pieces
ends with bitwise the numbers of an uninterrupted one. A store refuses a directory holding
the pieces of another request (other parameters, options or seed) in one line naming the
first difference.

:func:`realization_store` makes a store the one that
:func:`regensus.studies.montecarlo.run_realizations` uses when it is given none (the
command line sets it around a command).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path

import numpy as np

from regensus import checks
from regensus.atomic import atomic_write_bytes, atomic_write_text
from regensus.errors import OutputError

__all__ = ["PIECES_FORMAT", "RealizationStore", "RunPieces", "active_store", "first_difference",
           "identity_sha256", "realization_store"]

#: ``format`` of a store's manifest. 2: a realization's result holds its figures of merit
#: beside its powers, so pieces of format 1 cannot be continued.
PIECES_FORMAT = "regensus realization pieces 2"
_MANIFEST = "manifest.json"

_ACTIVE: list = []


def identity_sha256(identity: Mapping) -> str:
    """SHA-256 (hex) of the canonical JSON of a run's identity.

    Parameters
    ----------
    identity : mapping
        JSON-able data.

    Returns
    -------
    str
    """
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


class RunPieces:
    """The saved realizations of one Monte Carlo run of a store (:meth:`RealizationStore.open_run`).

    Parameters
    ----------
    store : RealizationStore
        The store.
    directory : Path
        ``run-K`` inside the store.
    n : int
        Realizations of the run.
    noun : str, optional
        What its pieces are, in messages; default ``"realizations"``.
    """

    def __init__(self, store: RealizationStore, directory: Path, n: int,
                 noun: str = "realizations") -> None:
        self.store = store
        self.directory = directory
        self.n = n
        self.noun = noun
        self.saved = 0
        self.manifest = {}
        self.shape = None  # of the pieces loaded: every piece of a run has one shape

    def load(self) -> dict:
        """The realizations saved so far, by index (an unreadable piece is left out).

        Returns
        -------
        dict of int to numpy.ndarray
        """
        found = {}
        if not self.directory.is_dir():
            return found
        for path in self.directory.glob("r*.npy"):
            try:
                r = int(path.stem[1:])
                if 0 <= r < self.n:
                    found[r] = np.load(path, allow_pickle=False)
            except (ValueError, OSError):
                continue  # written atomically, so only a foreign file is unreadable
        shapes = {value.shape for value in found.values()}
        if len(shapes) > 1:
            raise checks.invalid(self.store.name, self.store.directory, "must hold the pieces "
                                 f"of one run (they have {len(shapes)} different shapes)")
        self.shape = shapes.pop() if shapes else None
        self.saved = len(found)
        return found

    def save(self, r: int, value) -> None:
        """Save realization `r`'s result (numbers only) atomically.

        Parameters
        ----------
        r : int
            The realization's index.
        value : array_like
            Its result, a number or an array of numbers.
        """
        array = np.asarray(value)
        if array.dtype.kind not in "biuf":
            raise checks.invalid("realization result", type(value).__name__,
                                 "must be numbers to be saved as a piece")
        if self.shape is not None and array.shape != self.shape:
            raise checks.invalid(self.store.name, self.store.directory, "must hold the pieces "
                                 f"of this same run (they hold {int(np.prod(self.shape))} numbers "
                                 f"per realization, this run {array.size})")
        buffer = io.BytesIO()
        np.save(buffer, array, allow_pickle=False)
        self.store.write(self.directory / f"r{r:06d}.npy", buffer.getvalue())
        self.saved += 1


class RealizationStore:
    """A directory of finished realizations of one request, created when the first is saved.

    Parameters
    ----------
    directory : str or Path, optional
        Where the pieces go (``--resume DIR``): a new or empty directory, or one holding
        pieces of this same request. Default None: ``default_directory(sha256)``.
    identity : dict or callable, optional
        What fixes the run's numbers (JSON-able: parameters, options, seed, version), or a
        callable returning it when first needed; default ``{}``.
    default_directory : callable, optional
        ``default_directory(sha256) -> Path`` when `directory` is None.
    name : str, optional
        What `directory` was given as, the ``NAME`` of messages; default ``"--resume"``.
    """

    def __init__(self, directory=None, identity=None,
                 default_directory: Callable[[str], Path] | None = None,
                 name: str = "--resume") -> None:
        self._given = None if directory is None else Path(directory)
        self._identity_source = {} if identity is None else identity
        self._default = default_directory
        self.name = name
        self.runs: list[RunPieces] = []
        self._directory: Path | None = None
        self._identity: dict | None = None
        self.sha256 = ""

    @property
    def directory(self) -> Path:
        """The store's directory (the identity is resolved and the directory checked)."""
        self.prepare()
        return self._directory

    def prepare(self) -> None:
        """Resolve the identity and the directory; refuse one holding other pieces or files."""
        if self._directory is not None:
            return
        source = self._identity_source
        self._identity = dict(source() if callable(source) else source)
        self.sha256 = identity_sha256(self._identity)
        if self._given is not None:
            directory = self._given
        elif self._default is not None:
            directory = Path(self._default(self.sha256))
        else:
            raise checks.invalid("directory", None, "must be given (no default location)")
        self._check_directory(directory)
        self._directory = directory

    def _check_directory(self, directory: Path) -> None:
        if directory.exists() and not directory.is_dir():
            raise checks.invalid(self.name, directory, "must be a directory (it is a file)")
        manifest = directory / _MANIFEST
        if manifest.is_file():
            try:
                saved = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                saved = None
            if not isinstance(saved, dict) or saved.get("format") != PIECES_FORMAT:
                what = ("they are of an earlier format, which this version cannot continue: "
                        "remove the directory" if isinstance(saved, dict)
                        and str(saved.get("format", "")).startswith("regensus realization pieces")
                        else "its manifest.json is not one")
                raise checks.invalid(self.name, directory, f"must hold pieces of a regensus "
                                     f"run ({what})")
            if saved.get("sha256") != self.sha256:
                diff = first_difference(saved.get("identity"), self._identity)
                raise checks.invalid(self.name, directory, "must hold the pieces of this same "
                                     f"run (they are of another: {diff})")
        elif directory.is_dir() and any(directory.iterdir()):
            raise checks.invalid(self.name, directory, "must be a new or empty directory, or "
                                 "one holding a regensus run's pieces (it holds other files)")

    def open_run(self, seed: int, n: int, noun: str = "realizations") -> RunPieces:
        """The pieces of the next Monte Carlo run of the request (the K-th call: ``run-K``).

        Parameters
        ----------
        seed : int
            The run's seed.
        n : int
            Its realizations.
        noun : str, optional
            What its pieces are, in the messages (``"designs"`` of a sweep); default
            ``"realizations"``.

        Returns
        -------
        RunPieces
        """
        directory = self.directory / f"run-{len(self.runs) + 1}"
        expected = {"seed": int(seed), "realizations": int(n)}
        manifest = directory / _MANIFEST
        if manifest.is_file():
            try:
                saved = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                saved = None
            if saved != expected:
                raise checks.invalid(self.name, self.directory, "must hold the pieces of this "
                                     f"same run ({directory.name} is of {saved}, not {expected})")
        pieces = RunPieces(self, directory, int(n), noun)
        pieces.manifest = expected
        self.runs.append(pieces)
        return pieces

    def write(self, path: Path, data: bytes) -> None:
        """Write one file of the store atomically, its manifests first.

        Parameters
        ----------
        path : Path
            A file inside a ``run-K`` directory.
        data : bytes
            Its content.
        """
        try:
            try:
                self._write_once(path, data)
            except FileNotFoundError:
                # An identical run elsewhere finished and removed the shared default folder
                # meanwhile: make it again (its pieces held the same numbers).
                self._write_once(path, data)
        except OSError as exc:
            what = Path(exc.filename).name if exc.filename else path.name
            raise checks.invalid(self.name, self._directory, f"must be writable "
                                 f"({exc.strerror or exc} saving {what})", OutputError) from None

    def _write_once(self, path: Path, data: bytes) -> None:
        if not (self._directory / _MANIFEST).is_file():
            self._directory.mkdir(parents=True, exist_ok=True)
            atomic_write_text(self._directory / _MANIFEST, json.dumps(
                {"format": PIECES_FORMAT, "sha256": self.sha256,
                 "identity": self._identity}, indent=1, sort_keys=True) + "\n")
        run_manifest = path.parent / _MANIFEST
        if not run_manifest.is_file():
            path.parent.mkdir(exist_ok=True)
            run = next(p for p in self.runs if p.directory == path.parent)
            atomic_write_text(run_manifest, json.dumps(run.manifest) + "\n")
        atomic_write_bytes(path, data)

    @property
    def saved(self) -> int:
        """Realizations saved so far, over every run."""
        return sum(p.saved for p in self.runs)

    @property
    def total(self) -> int:
        """Realizations of the runs opened so far."""
        return sum(p.n for p in self.runs)

    def remove(self) -> None:
        """Remove the pieces and manifests, and the directory when nothing else is left."""
        if self._directory is None or not self._directory.is_dir():
            return
        for run in self._directory.glob("run-*"):
            if run.is_dir():
                for path in list(run.glob("r*.npy")) + [run / _MANIFEST]:
                    with contextlib.suppress(OSError):
                        path.unlink()
                with contextlib.suppress(OSError):
                    run.rmdir()
        with contextlib.suppress(OSError):
            (self._directory / _MANIFEST).unlink()
        with contextlib.suppress(OSError):
            self._directory.rmdir()  # only when empty

    def _resume_option(self) -> str:
        """``--resume DIR``, the directory quoted when the shell would split it."""
        where = os.fspath(self._directory)
        plain = not any(c in where for c in " '\"$")
        return f"--resume {where if plain else repr(where)}"

    def _noun(self) -> str:
        """What the pieces are: the runs' noun (``"realizations"`` unless they say)."""
        nouns = {p.noun for p in self.runs}
        return nouns.pop() if len(nouns) == 1 else "pieces"

    def interrupted_text(self) -> str:
        """What an interruption leaves: ``37 of 100 realizations saved in DIR; continue with
        --resume DIR`` (the runs' noun: ``designs`` of a sweep), or ``""`` when nothing was
        saved (the store is then removed). Pieces of several runs of a noun other than
        realizations (an optimizer's batches) are counted without a total:
        ``412 evaluations saved in DIR (11 batches); ...``.

        Returns
        -------
        str
        """
        if self._directory is None or self.saved == 0:
            self.remove()
            return ""
        noun = self._noun()
        if noun == "realizations" or len(self.runs) == 1:
            count = f"{self.saved} of {self.total} {noun} saved in {self._directory}"
        else:
            count = f"{self.saved} {noun} saved in {self._directory} ({len(self.runs)} batches)"
        return f"{count}; continue with {self._resume_option()}"

    def kept_text(self) -> str:
        """After a failed run: ``37 realizations kept in DIR; the same command or --resume DIR
        continues from them``, or ``""`` when none was saved (the store is then removed).

        Returns
        -------
        str
        """
        if self._directory is None or self.saved == 0:
            self.remove()
            return ""
        return (f"{self.saved} {self._noun()} kept in {self._directory}; the same command or "
                f"{self._resume_option()} continues from them")


def first_difference(saved, now, where: str = "") -> str:
    """The first place two JSON-able values differ, as ``options.seed = 2 (this run: 1)``.

    Parameters
    ----------
    saved, now : object
        The stored and the current identity.
    where : str, optional
        Key path so far; default ``""``.

    Returns
    -------
    str
    """
    if isinstance(saved, Mapping) and isinstance(now, Mapping):
        for key in sorted(set(saved) | set(now)):
            if saved.get(key) != now.get(key):
                return first_difference(saved.get(key), now.get(key),
                                        f"{where}.{key}" if where else str(key))
    return f"{where or 'identity'} = {saved!r} (this run: {now!r})"


@contextlib.contextmanager
def realization_store(store: RealizationStore) -> Iterator[RealizationStore]:
    """Make `store` the one :func:`~regensus.studies.montecarlo.run_realizations` uses by
    default inside the block.

    Parameters
    ----------
    store : RealizationStore

    Yields
    ------
    RealizationStore
        `store`.
    """
    _ACTIVE.append(store)
    try:
        yield store
    finally:
        _ACTIVE.remove(store)


def active_store() -> RealizationStore | None:
    """The store of the innermost :func:`realization_store` block, or None.

    Returns
    -------
    RealizationStore or None
    """
    return _ACTIVE[-1] if _ACTIVE else None
