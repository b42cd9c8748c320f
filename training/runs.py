"""Run directories: data only, every file written atomically (temp file + `os.replace`), so an
interrupted run never leaves a half-written file, and a run can resume from its last complete
checkpoint.

Loading a run folder never executes code from it: every file pam-envs reads back is JSON, CSV,
an ``.npz`` read with ``allow_pickle=False``, or a ``.pt`` of tensors read with
``torch.load(..., weights_only=True)``. Policies are rebuilt from run.json's config and their
weights; nothing is unpickled. Folders of older releases, which held pickles
(``checkpoint.pkl``, ``vecnormalize.pkl``), are refused (`refuse_pickles`).

A run directory holds:
``run.json``          env id, algorithm, seed, budget, env kwargs, config, command, package
                      versions, git revision, start time (written once, checked on resume)
``curve.csv``         learning curve: one row per generation / training episode
``timing.csv``        wall time: env steps and the cumulative wall time (s) at each checkpoint,
                      summed over resumed sessions (kept apart from the curve, which repeats
                      bit for bit on any machine)
``checkpoint.json``   what a resume needs (see `pam_envs.training.rl` and `.search`); written last
                      after each chunk / generation: the commit point of a checkpoint
``checkpoint-K.npz``  RL: arrays of checkpoint K (replay buffer, normalizer, env replay, RNG keys)
``checkpoint-K.pt``   RL: tensors of checkpoint K (policy and optimizer state dicts, torch RNG)
``policy.json``       GA / CMA-ES: the trained parametric policy (what `eval` reads)
``policy.pt``         RL: the policy's state dict (what `eval` reads, with run.json's config)
``vecnormalize.json`` RL with `normalize`: the observation normalizer `eval` applies
``model.zip``         RL: the same model in stable-baselines3's format, for users (never read)
``eval.json``         the final evaluation (see `pam_envs.training.evaluate`)
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

_UMASK = os.umask(0)
os.umask(_UMASK)
PACKAGES = ("pam-envs", "numpy", "gymnasium", "mujoco", "stable-baselines3", "torch", "cma")


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write `data` to `path` through a temp file in the same folder and `os.replace`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def atomic_write_json(path: str | Path, obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True, default=_jsonable) + "\n")


class RunFolderError(ValueError):
    """A run folder (or a file in it) that cannot be used: the message names the file."""


def read_json(path: str | Path) -> Any:
    """A JSON file (RunFolderError naming it if it is missing or not JSON)."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise RunFolderError(f"{path}: no such file") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise RunFolderError(f"{path}: not a JSON file ({e})") from None


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """`arrays` as the bytes of an .npz file (numeric and bool arrays only: no object arrays)."""
    buf = io.BytesIO()
    np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})  # type: ignore[arg-type]
    return buf.getvalue()


def load_npz(path: Path, digest: str | None = None) -> dict[str, np.ndarray]:
    """The arrays of an .npz file, read with allow_pickle=False (an object array, which would
    need unpickling, is refused); `digest`: its expected sha256."""
    data = _read_checked(path, digest)
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            return {k: npz[k] for k in npz.files}
    except Exception as e:  # noqa: BLE001 - any malformed file is the same refusal
        raise RunFolderError(f"{path}: not a plain .npz of numeric arrays ({_first_line(e)})") from None


def tensor_bytes(obj: Any) -> bytes:
    """`obj` (nested dicts / lists of tensors and plain values) as the bytes of `torch.save`."""
    import torch

    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


def load_tensors(path: Path, digest: str | None = None) -> Any:
    """A `torch.save` file read with `torch.load(..., weights_only=True)`: tensors, dicts, lists
    and plain values only (anything else, e.g. a pickled object, is refused, never run)."""
    import torch

    data = _read_checked(path, digest)
    try:
        return torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except Exception as e:  # noqa: BLE001 - UnpicklingError, RuntimeError of a bad zip, ...
        raise RunFolderError(
            f"{path}: not a plain file of tensors, refused by torch.load(weights_only=True) ({_first_line(e)})"
        ) from None


def _read_checked(path: Path, digest: str | None) -> bytes:
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise RunFolderError(f"{path}: no such file (the checkpoint is incomplete)") from None
    if digest is not None and sha256(data) != digest:
        raise RunFolderError(
            f"{path}: its sha256 does not match checkpoint.json (the file was changed or the checkpoint is incomplete)"
        )
    return data


def _first_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0]}" if text else type(e).__name__


LEGACY_PICKLES = ("checkpoint.pkl", "vecnormalize.pkl")
_CHECKPOINT_FILE = re.compile(r"checkpoint-(\d+)\.(npz|pt)")


def refuse_pickles(path: str | Path) -> None:
    """RunFolderError if the run folder holds a pickle of an older pam-envs (loading a pickle
    runs whatever code it names; such files are never read)."""
    path = Path(path)
    found = [name for name in LEGACY_PICKLES if (path / name).exists()]
    if not found:
        return
    rerun = "re-run the training into a new folder (same `pam-envs train` arguments, another --out)"
    try:
        meta = json.loads((path / "run.json").read_text())
        rerun = (
            f"re-run it into a new folder: pam-envs train --env {meta['env_id']} --algo {meta['algo']} "
            f"--seed {meta['seed']} --budget {meta['budget']} --out NEW_FOLDER (with its --config and "
            f"--env-kwargs, recorded in run.json)"
        )
    except (OSError, ValueError, KeyError, TypeError):
        pass
    raise RunFolderError(
        f"{path}: holds {' and '.join(found)}, pickle files of an older pam-envs; pickles can "
        f"run arbitrary code when loaded, so they are never read: {rerun}"
    )


def remove_stale_checkpoints(path: str | Path, keep: int) -> None:
    """Delete the ``checkpoint-K.npz/.pt`` files of checkpoints other than `keep`."""
    for f in Path(path).iterdir():
        m = _CHECKPOINT_FILE.fullmatch(f.name)
        if m and int(m.group(1)) != keep:
            f.unlink(missing_ok=True)


def check_output_file(flag: str, path: str | Path) -> Path:
    """A file an option will write (`--json`, `--md`, `--video`): not a folder, in a folder that
    exists or can be created and is writable. ValueError naming `flag` otherwise."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{flag} {path}: is a folder; give a file name")
    _check_creatable(flag, path.parent)
    return path


def check_new_folder(flag: str, path: str | Path) -> Path:
    """A folder an option will create (`export --out`): absent or empty, creatable. ValueError
    naming `flag` otherwise."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{flag} {path}: is a file; give a new or empty folder")
    if path.is_dir() and any(path.iterdir()):
        raise ValueError(f"{flag} {path}: the folder is not empty; give a new or empty folder")
    _check_creatable(flag, path.parent if not path.exists() else path)
    return path


def _check_creatable(flag: str, folder: Path) -> None:
    """`folder` exists as a writable folder, or can be created (its first existing ancestor is)."""
    ancestor = folder
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if ancestor.exists() and not ancestor.is_dir():
        raise ValueError(f"{flag} {folder}: {ancestor} is a file, not a folder")
    if not os.access(ancestor if ancestor.exists() else Path.cwd(), os.W_OK):
        raise ValueError(f"{flag} {folder}: {ancestor} is not writable")


def _jsonable(x: Any) -> Any:
    if hasattr(x, "tolist"):  # numpy arrays and scalars
        return x.tolist()
    raise TypeError(f"not JSON serializable: {type(x).__name__}")


def package_versions() -> dict[str, str]:
    """Installed versions of the packages a result depends on, plus Python and the platform."""
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def git_revision(path: str | Path | None = None) -> str:
    """The source tree's commit (with ``-dirty`` when modified), or ``unknown`` outside git."""
    cwd = Path(path or __file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=10)
        if rev.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
        return rev.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


class RunDir:
    """One training run's folder. `RunDir.create` starts or resumes it (same identity only)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    @staticmethod
    def check(path: str | Path, identity: dict[str, Any], config: dict[str, Any]) -> bool:
        """Whether `path` can hold the run of `identity` and `config`, without writing anything:
        True if it is that run already (a resume), False if it is new or an empty folder.
        RunFolderError if it is a file, a non-empty folder without run.json (not a run), another
        run, or a run of an older pam-envs (pickles)."""
        path = Path(path)
        if path.exists() and not path.is_dir():
            raise RunFolderError(f"--out {path}: is a file, not a run folder")
        meta_path = path / "run.json"
        if not meta_path.exists():
            if path.is_dir() and any(path.iterdir()):
                raise RunFolderError(
                    f"--out {path}: the folder is not empty and holds no run.json, so it is not a "
                    "pam-envs run; give a new or empty folder"
                )
            _check_creatable("--out", path)
            return False
        meta = read_json(meta_path)
        if not isinstance(meta, dict):
            raise RunFolderError(f"{meta_path}: must hold a JSON object, got {type(meta).__name__}")
        old = {k: meta.get(k) for k in identity} | {"config": meta.get("config")}
        new = json.loads(json.dumps(identity | {"config": config}, default=_jsonable))
        if old != new:
            raise RunFolderError(f"--out {path}: holds a different run ({old}); choose another folder to start {new}")
        refuse_pickles(path)
        return True

    @classmethod
    def create(
        cls, path: str | Path, identity: dict[str, Any], config: dict[str, Any], command: str | None = None
    ) -> RunDir:
        """Open `path` for the run described by `identity` (env, algo, seed, budget, env_kwargs);
        `command` is the command line that makes the run (default: this process's).

        A new (or empty) folder gets ``run.json``; an existing one must hold the same identity and
        config (see `check`: resuming someone else's run would silently mix results).
        """
        run = cls(path)
        if cls.check(path, identity, config):
            return run
        atomic_write_json(
            run.path / "run.json",
            identity
            | {
                "config": config,
                "command": command or " ".join(sys.argv),
                "versions": package_versions(),
                "git_revision": git_revision(),
                "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            },
        )
        return run

    @property
    def meta(self) -> dict[str, Any]:
        return read_meta(self.path)

    def file(self, name: str) -> Path:
        return self.path / name

    def write_curve(self, rows: list[dict[str, float]]) -> None:
        """Rewrite ``curve.csv`` with all rows so far (atomically)."""
        self._write_csv("curve.csv", rows)

    def read_curve(self) -> list[dict[str, float]]:
        return self._read_csv("curve.csv")

    def record_wall_time(self, env_steps: int, elapsed: float) -> None:
        """Append to ``timing.csv`` the checkpoint at `env_steps`, `elapsed` s of wall time after
        the previous one (or the session's start): the cumulative time survives resumes; a
        session's time after its last checkpoint is not counted."""
        rows = self.read_wall_times()
        total = (rows[-1]["wall_time_s"] if rows else 0.0) + float(elapsed)
        self._write_csv("timing.csv", rows + [{"env_steps": float(env_steps), "wall_time_s": total}])

    def read_wall_times(self) -> list[dict[str, float]]:
        """Rows of ``timing.csv`` (env_steps, wall_time_s), [] for runs without one."""
        return self._read_csv("timing.csv")

    def _write_csv(self, name: str, rows: list[dict[str, float]]) -> None:
        if not rows:
            return
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
        atomic_write_text(self.path / name, buf.getvalue())

    def _read_csv(self, name: str) -> list[dict[str, float]]:
        path = self.path / name
        if not path.exists():
            return []
        with path.open() as f:
            return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


_META_KEYS = {"env_id": str, "algo": str, "seed": int, "budget": int, "env_kwargs": dict, "config": dict}


def read_meta(path: str | Path) -> dict[str, Any]:
    """run.json of the run folder `path`, checked: a JSON object with env_id, algo, seed, budget,
    env_kwargs and config of the right types (RunFolderError naming what is missing)."""
    meta_path = Path(path) / "run.json"
    if not meta_path.exists():
        raise RunFolderError(f"{path}: no run.json (not a run folder of `pam-envs train`)")
    meta = read_json(meta_path)
    if not isinstance(meta, dict):
        raise RunFolderError(f"{meta_path}: must hold a JSON object, got {type(meta).__name__}")
    for key, kind in _META_KEYS.items():
        if key not in meta:
            raise RunFolderError(f"{meta_path}: has no {key!r} (not a complete run.json of `pam-envs train`)")
        if not isinstance(meta[key], kind) or isinstance(meta[key], bool):
            raise RunFolderError(f"{meta_path}: {key!r} must be a JSON {kind.__name__}, got {meta[key]!r}")
    return meta


def progress_bar(enabled: bool, total: int, initial: int, desc: str, unit: str):
    """A tqdm bar on stderr (None when disabled)."""
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=desc, unit=unit, leave=False)
