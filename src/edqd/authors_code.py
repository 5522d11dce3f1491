"""The authors' code as a program: check a user's checkout, build it, run one treatment and seed headless.

Issue 33 item 3 (docs/authors-arm.md). The checkout is the user's (asteyven/EDQD-GECCO2018, a modified roborobo3
with the project ``prj/EDQD``); nothing of it is copied into this repository. Building runs its own Makefile in
the checkout (the binary ``roborobo`` lands there); a run writes only into its output directory.

One run is the authors' GECCO properties file of the treatment (authors-code §13) with only the seed changed:
the treatment's file and the two shared files it imports written out into one (roborobo stops on a key defined
twice, so an override cannot follow an import), with the ``gRandomSeed`` line replaced. It runs as the authors'
``replicate.py`` runs it (authors-code §16.2): in the checkout (the imports and the images are relative to it),
SDL's video driver "dummy", ``-l <properties> -o <output directory>``.
"""

from __future__ import annotations

import json
import os
import re
import resource
import subprocess
import time
from pathlib import Path

TREATMENT_FILES = {
    "EDQD-R": "GECCO2018-EXP_EDQD-R.properties",
    "EDQD-M1": "GECCO2018-EXP_EDQD-M1.properties",
    "EDQD-M2": "GECCO2018-EXP_EDQD-M2.properties",
    "EDQD-M3": "GECCO2018-EXP_EDQD-M3.properties",
    "mEDEA-fps": "GECCO2018-EXP_mEDEA-fps.properties",
}
"""Our treatment -> the authors' properties file under config/ (authors-code §1, §13)."""
SHARED_FILES = ("GECCO2018-EDQD-general.properties", "GECCO2018-EDQD-objects.properties")
CHECKOUT_NEEDS = ("Makefile", "prj/EDQD/src", "prj/EDQD/include", "src/core", "data/env_circle1000_environment.bmp",
                  *(f"config/{f}" for f in (*TREATMENT_FILES.values(), *SHARED_FILES)))
"""What a checkout of the authors' repository must hold for this arm."""
BINARY = "roborobo"
PROPERTIES_FILE = "run.properties"
RUN_FILE = "authors_run.json"
LOG_DIR = "logs"
SEED_MAX = 2**31 - 1
"""gRandomSeed is a C int; -1 would mean a time-based seed."""


ARM_DEFAULTS: dict[str, object] = {
    "authors_code": None,
    "authors_treatments": list(TREATMENT_FILES),
    "authors_seeds": 30,
    "authors_generations": 1000,
}
"""The authors' arm's settings (target ``authors``), given with ``--config KEY=VALUE``: the user's checkout; the
treatments; runs per treatment (gRandomSeed 0..seeds-1, the authors' seeds being unknown, authors-code §17); the
generations our analysis reads of each full run of 1005 (the paper's tables are at generation 1000, Q25). They are
not keys of config.yaml (edqd.config knows its keys), so the main workflow never sees them."""


class AuthorsCodeError(ValueError):
    """The checkout, a treatment, a seed or a run of the authors' code is not usable; the message says which."""


def arm_settings(config: dict, overrides: dict) -> dict[str, object]:
    """Take the arm's keys (``authors_*``) out of Snakemake's config and --config values, checked, defaults filled.

    Both dicts are changed in place: what remains is the main workflow's config as before.
    """
    given = {k: config.pop(k) for k in list(config) if str(k).startswith("authors_")}
    for k in [k for k in overrides if str(k).startswith("authors_")]:
        given[k] = overrides.pop(k)
    unknown = sorted(set(given) - set(ARM_DEFAULTS))
    if unknown:
        raise AuthorsCodeError(f"config: unknown key(s) {unknown}; allowed for the authors' arm: "
                               f"{sorted(ARM_DEFAULTS)}")
    out = {**ARM_DEFAULTS, **given}
    t = out["authors_treatments"]
    if isinstance(t, str):
        t = [t]
    if not isinstance(t, list) or not t or len(set(t)) != len(t) or any(x not in TREATMENT_FILES for x in t):
        raise AuthorsCodeError(f"authors_treatments: got {t!r}, allowed: a list of distinct treatments of "
                               f"{', '.join(TREATMENT_FILES)}")
    out["authors_treatments"] = list(t)
    for key, hi in (("authors_seeds", 10000), ("authors_generations", 1005)):
        v = out[key]
        if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= hi:
            raise AuthorsCodeError(f"{key}: got {v!r}, allowed: an integer in [1, {hi}]")
    code = out["authors_code"]
    if code is not None and not isinstance(code, str):
        raise AuthorsCodeError(f"authors_code: got {code!r}, allowed: the path of a checkout")
    return out


def check_checkout(code: Path | str | None) -> Path:
    """The checkout as an absolute path, or an error naming what is missing (before any work starts)."""
    if code is None or str(code).strip() in ("", "None", "null"):
        raise AuthorsCodeError("authors_code: not set; name a checkout of the authors' repository "
                               "(asteyven/EDQD-GECCO2018), e.g. --config authors_code=/path/to/EDQD-GECCO2018")
    path = Path(code).expanduser().resolve()
    if not path.is_dir():
        raise AuthorsCodeError(f"authors_code: {code!s} is not a directory; allowed: a checkout of "
                               "asteyven/EDQD-GECCO2018")
    missing = [n for n in CHECKOUT_NEEDS if not (path / n).exists()]
    if missing:
        raise AuthorsCodeError(f"authors_code: {code!s} is not a checkout of asteyven/EDQD-GECCO2018 with prj/EDQD: "
                               f"it lacks {', '.join(missing[:4])}{' ...' if len(missing) > 4 else ''}")
    return path


def check_treatment(treatment: str) -> str:
    """``treatment`` if the authors have a properties file for it."""
    if treatment not in TREATMENT_FILES:
        raise AuthorsCodeError(f"treatment: got {treatment!r}, allowed: {', '.join(TREATMENT_FILES)}")
    return treatment


def check_seed(seed: int) -> int:
    """A seed the authors' ``gRandomSeed`` can hold as a fixed seed: 0 .. 2**31 - 1."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= SEED_MAX:
        raise AuthorsCodeError(f"seed: got {seed!r}, allowed: an integer in [0, {SEED_MAX}] (gRandomSeed is a C int; "
                               "-1 would be time-based)")
    return seed


def _set_key(lines: list[str], key: str, value: int, where: str) -> list[str]:
    """``lines`` with the one line defining ``key`` replaced by ``key = value``; an error unless exactly one."""
    pat = re.compile(rf"\s*{re.escape(key)}\s*=")
    hits = [k for k, ln in enumerate(lines) if pat.match(ln)]
    if len(hits) != 1:
        raise AuthorsCodeError(f"{where}: {len(hits)} lines define {key}, need exactly one to change")
    out = list(lines)
    out[hits[0]] = f"{key} = {value}  # edqd authors-run; the authors' line: {lines[hits[0]].strip()}"
    return out


def properties_text(code: Path | str, treatment: str, seed: int, max_it: int | None = None) -> str:
    """The run's properties: the treatment's GECCO files of the checkout, only the seed (and for a trial, gMaxIt) set.

    roborobo refuses a key defined twice (an override cannot simply follow an ``import(...)``), so the three files
    are written out into one: the treatment's own lines (its imports left out), the general file with its
    ``gRandomSeed`` line replaced, the objects file.
    """
    check_treatment(treatment)
    check_seed(seed)
    if max_it is not None and (isinstance(max_it, bool) or not isinstance(max_it, int) or max_it < 1600):
        raise AuthorsCodeError(f"max_it: got {max_it!r}, allowed: an integer >= 1600 (two generations of 800)")
    config = Path(code) / "config"
    parts = []
    for name in (TREATMENT_FILES[treatment], *SHARED_FILES):
        path = config / name
        try:
            lines = path.read_text(encoding="ascii").splitlines()
        except (OSError, UnicodeDecodeError) as e:
            raise AuthorsCodeError(f"authors_code: {path}: cannot read ({e})") from None
        lines = [ln for ln in lines if not ln.startswith("import(")]
        if name == SHARED_FILES[0]:
            lines = _set_key(lines, "gRandomSeed", seed, str(path))
            if max_it is not None:
                lines = _set_key(lines, "gMaxIt", max_it, str(path))
        parts += [f"# ==== edqd authors-run: {name} of the authors' checkout", *lines]
    return "\n".join(parts) + "\n"


def build(code: Path) -> Path:
    """``make`` in the checkout (its own Makefile: -O3 -std=c++11, SDL2, boost_serialization); the binary."""
    code = check_checkout(code)
    proc = subprocess.run(["make"], cwd=code, capture_output=True, text=True, check=False)
    binary = code / BINARY
    if proc.returncode != 0 or not binary.is_file():
        tail = " | ".join((proc.stdout + proc.stderr).strip().splitlines()[-3:])
        raise AuthorsCodeError(f"authors_code: make in {code} failed (status {proc.returncode}): {tail}; the "
                               "packages it needs: scripts/setup-authors.sh")
    return binary


def run(code: Path, treatment: str, seed: int, out: Path, max_it: int | None = None) -> dict[str, object]:
    """One headless run into ``out/logs``; ``out/authors_run.json`` records it (treatment, seed, times)."""
    code = check_checkout(code)
    binary = code / BINARY
    if not binary.is_file():
        raise AuthorsCodeError(f"authors_code: {binary} missing; build it first (edqd authors-build)")
    out = Path(out).resolve()
    logs = out / LOG_DIR
    if logs.exists() and any(logs.iterdir()):
        raise AuthorsCodeError(f"--out: {logs} is not empty; a run needs an empty output directory")
    logs.mkdir(parents=True, exist_ok=True)
    props = out / PROPERTIES_FILE
    props.write_text(properties_text(code, treatment, seed, max_it))
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    with open(logs / "output.stdout", "wb") as so, open(logs / "output.stderr", "wb") as se:
        rc = subprocess.run([str(binary), "-l", str(props), "-o", str(logs)], cwd=code, env=env, stdout=so,
                            stderr=se, stdin=subprocess.DEVNULL, check=False).returncode
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if rc != 0:
        tail = " | ".join((logs / "output.stderr").read_text(errors="replace").strip().splitlines()[-3:])
        raise AuthorsCodeError(f"the authors' roborobo exited with status {rc} ({logs}/output.stderr: {tail})")
    record = {"treatment": treatment, "seed": seed, "max_it": max_it, "properties": PROPERTIES_FILE,
              "wall_s": round(wall, 1), "cpu_s": round((after.ru_utime - before.ru_utime)
                                                        + (after.ru_stime - before.ru_stime), 1),
              "checkout": str(code)}
    (out / RUN_FILE).write_text(json.dumps(record, indent=1) + "\n")
    return record


__all__ = ["ARM_DEFAULTS", "BINARY", "CHECKOUT_NEEDS", "LOG_DIR", "RUN_FILE", "TREATMENT_FILES", "AuthorsCodeError",
           "arm_settings", "build", "check_checkout", "check_seed", "check_treatment", "properties_text", "run"]
