"""The deep runner's checkpoint file: arrays and JSON settings, never code (numpy only, no JAX).

A checkpoint is one uncompressed ``.npz`` archive (a zip of ``.npy`` arrays, written whole by
:func:`rlcore.files.atomic_file`) with these entries:

* ``settings``: the UTF-8 bytes (a ``uint8`` array) of a JSON object ``{"format": FORMAT,
  "version": VERSION, "config": <DeepConfig as a dict>, "lrs": [...], "seeds": [...],
  "bin_frames": B, "bins": n, "carry": [[shape, dtype], ...]}``;
* ``returns``, ``episodes``: ``float64`` arrays ``S x K x n``, the curves so far
  (:class:`rlcore.deep.runner.Curves`);
* ``carry_000`` ... : the leaves of the runner's state (``Carry``: network, traces, optimiser
  moments, game, keys, counters), in ``jax.tree`` order, each ``S x K x ...``.

It is read with ``numpy.load(..., allow_pickle=False)``, so nothing in the file can run: an
object array (a pickle) is refused by numpy, and anything that is not such an archive (a pickle,
a truncated or empty file) is refused here with one sentence.  Before a run resumes, the
settings must be the run's own, every entry present, stored uncompressed (so no entry is larger
than the file: no zip bomb), and every array of the shape and dtype the settings imply (the
carry's leaves by the runner, which derives them from the settings with ``jax.eval_shape``).
The stored curves cannot be recomputed without the run, so they are checked for range
(:func:`check_curves`).
"""

from __future__ import annotations

import json
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..files import atomic_file

FORMAT = "rlcore deep checkpoint"
VERSION = 1
#: No MinAtar game pays more than this in one frame: a point per object hit or collected on its
#: 10 x 10 board, and Seaquest's surfacing bonus (at most 10).  Rewards are whole and non-negative.
MAX_REWARD_PER_FRAME = 100
#: The settings entry is small; a larger one is not ours.
MAX_SETTINGS_BYTES = 1 << 20
_CARRY = re.compile(r"carry_\d{3}")


def run_settings(config: dict, lrs, seeds, bin_frames: int) -> dict:
    """What identifies a run: a checkpoint resumes only a run with exactly these settings."""
    return {"config": dict(config), "lrs": [float(x) for x in lrs], "seeds": [int(s) for s in seeds],
            "bin_frames": int(bin_frames)}


@dataclass(frozen=True)
class Checkpoint:
    """A checkpoint's contents: ``bins`` bins done, the curves so far and the carry's leaves."""

    bins: int
    returns: np.ndarray
    episodes: np.ndarray
    leaves: list


def write(path, settings: dict, leaves, returns: np.ndarray, episodes: np.ndarray) -> None:
    """Save a run's state to ``path`` whole (a new temporary file, renamed), readable by its owner only."""
    leaves = [np.asarray(x) for x in leaves]
    returns, episodes = np.asarray(returns, np.float64), np.asarray(episodes, np.float64)
    doc = {"format": FORMAT, "version": VERSION, **settings, "bins": int(returns.shape[-1]),
           "carry": [[list(x.shape), x.dtype.str] for x in leaves]}
    arrays = {"settings": np.frombuffer(json.dumps(doc).encode("utf-8"), np.uint8), "returns": returns,
              "episodes": episodes, **{f"carry_{i:03d}": x for i, x in enumerate(leaves)}}
    try:
        with atomic_file(path, private=True) as f:
            np.savez(f, **arrays)
    except OSError as err:
        raise InputError(f"Cannot write the checkpoint {path}: {err.strerror or err}.") from None


def _not_ours(path, why: str = "") -> InputError:
    return InputError(f"{path} is not a checkpoint of this command{why} (remove it to start afresh).")


def read(path, settings: dict, carry_specs=None) -> Checkpoint:
    """The checkpoint at ``path`` of the run ``settings`` (:func:`run_settings`), checked.

    ``carry_specs`` (``[(shape, dtype), ...]``, the runner's state for these settings) are the
    carry's expected leaves; without them (the CLI's check before JAX is loaded) the leaves must
    be what the file's own settings list.  Anything else raises :class:`InputError`, one sentence."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"The checkpoint {path} is not a file.")
    try:
        with open(path, "rb") as f:
            if f.read(4) != b"PK\x03\x04":
                raise _not_ours(path)
            f.seek(0)
            with zipfile.ZipFile(f) as z:
                infos = {i.filename: i for i in z.infolist()}
            names = {n.removesuffix(".npy") for n in infos}
            if len(names) != len(infos) or not all(n.endswith(".npy") for n in infos) \
                    or not {"settings", "returns", "episodes"} <= names \
                    or not all(_CARRY.fullmatch(n) for n in names - {"settings", "returns", "episodes"}):
                raise _not_ours(path, " (other entries)")
            if any(i.compress_type != zipfile.ZIP_STORED for i in infos.values()) \
                    or infos["settings.npy"].file_size > MAX_SETTINGS_BYTES:
                raise _not_ours(path, " (compressed entries)")
            f.seek(0)
            with np.load(f, allow_pickle=False) as npz:
                doc = _settings_doc(path, npz["settings"])
                check_settings(path, doc, settings)
                n_leaves = len(doc["carry"]) if carry_specs is None else len(carry_specs)
                if names != {"settings", "returns", "episodes", *(f"carry_{i:03d}" for i in range(n_leaves))}:
                    raise _not_ours(path, " (its state has other parts than this run's)")
                specs = carry_specs if carry_specs is not None else [(tuple(s), np.dtype(d)) for s, d in doc["carry"]]
                leaves = []
                for i, (shape, dtype) in enumerate(specs):
                    leaf = npz[f"carry_{i:03d}"]
                    if leaf.shape != tuple(shape) or leaf.dtype != np.dtype(dtype):
                        raise _not_ours(path, f" (part {i} of its state is {leaf.dtype}{list(leaf.shape)}, "
                                              f"this run's is {np.dtype(dtype)}{list(shape)})")
                    leaves.append(leaf)
                returns, episodes = npz["returns"], npz["episodes"]
    except InputError:
        raise
    except OSError as err:
        raise InputError(f"Cannot read the checkpoint {path}: {err.strerror or err}.") from None
    except Exception:  # noqa: BLE001 - whatever numpy or zipfile raise on bytes that are not ours
        raise _not_ours(path) from None
    bins = doc["bins"]
    check_curves(path, returns, episodes, len(settings["seeds"]), len(settings["lrs"]), bins, settings["bin_frames"])
    return Checkpoint(bins, returns, episodes, leaves)


def _settings_doc(path, raw: np.ndarray) -> dict:
    if raw.dtype != np.uint8 or raw.ndim != 1:
        raise _not_ours(path)
    doc = json.loads(raw.tobytes().decode("utf-8"))
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise _not_ours(path)
    if doc.get("version") != VERSION:
        raise InputError(f"The checkpoint {path} is of format version {str(doc.get('version'))[:20]}; this "
                         f"version of rlcore reads version {VERSION} (remove it to start afresh).")
    bins, carry = doc.get("bins"), doc.get("carry")
    if type(bins) is not int or bins < 0 or not isinstance(carry, list) or not all(
            isinstance(c, list) and len(c) == 2 and isinstance(c[0], list) and all(type(n) is int and n >= 0
                                                                                 for n in c[0])
            and isinstance(c[1], str) for c in carry):
        raise _not_ours(path, " (its settings are damaged)")
    for _, dtype in carry:
        if np.dtype(dtype).kind not in "biuf":          # numbers only: never an object array
            raise _not_ours(path, " (its settings are damaged)")
    return doc


def check_settings(path, doc: dict, settings: dict) -> None:
    """:class:`InputError` unless the checkpoint's settings are the run's."""
    if {k: doc.get(k) for k in settings} != json.loads(json.dumps(settings)):
        raise InputError(f"The checkpoint {path} was written by a run with other settings "
                         "(remove it, or give the same game, algorithm, step sizes, seeds and --bin).")


def check_curves(path, returns: np.ndarray, episodes: np.ndarray, n_seeds: int, n_lrs: int, bins: int,
                 bin_frames: int) -> None:
    """The stored curves are ones a run could have made: ``float64`` of shape ``S x K x bins``,
    whole numbers, per bin at most ``bin_frames`` episodes and no return without an episode,
    returns non-negative and, summed up to any bin, at most :data:`MAX_REWARD_PER_FRAME` per
    frame played so far."""
    shape = (n_seeds, n_lrs, bins)
    for name, a in (("returns", returns), ("episodes", episodes)):
        if a.dtype != np.float64 or a.shape != shape:
            raise _not_ours(path, f" (its {name} are {a.dtype}{list(a.shape)}, this run's float64{list(shape)})")
        if not (np.all(np.isfinite(a)) and np.all(a >= 0) and np.all(a == np.round(a))):
            raise _not_ours(path, f" (its {name} are not non-negative whole numbers)")
    frames_played = bin_frames * np.arange(1, bins + 1)
    if np.any(episodes > bin_frames) or np.any((episodes == 0) & (returns != 0)) \
            or np.any(np.cumsum(returns, axis=-1) > MAX_REWARD_PER_FRAME * frames_played):
        raise _not_ours(path, " (its curves are out of range: more episodes or reward than the frames allow)")
