"""``key=value`` options of the scripts that are not Hydra apps, checked before any work.

Hydra rejects an unknown key through the ConfigStore schema; these scripts take a few
options of their own, so the same promises are kept here: an unknown key, a value of the
wrong type or out of range fails at once, naming the key, and the project's own errors end
the script with their message rather than a traceback.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager

from hydra.errors import ConfigCompositionException
from omegaconf import DictConfig, OmegaConf

from vdemo.config import ConfigError


def parse_options(argv: list[str], allowed) -> DictConfig:
    bad = [a for a in argv if "=" not in a]
    if bad:
        raise ConfigError(f"expected key=value, got {bad}; options: {', '.join(allowed)}")
    opts = OmegaConf.from_dotlist(argv)
    unknown = set(opts) - set(allowed)
    if unknown:
        raise ConfigError(f"unknown option(s) {sorted(unknown)}: choose {', '.join(allowed)}")
    return opts


def int_option(opts, key: str, default: int, lo: int | None = None) -> int:
    value = opts.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{key}={value!r} must be an integer")
    if lo is not None and value < lo:
        raise ConfigError(f"{key}={value} must be >= {lo}")
    return value


def list_option(opts, key: str) -> list[str] | None:
    """A list of names given as ``key=a`` or ``key=[a,b]``; None when not given."""
    if key not in opts:
        return None
    value = opts[key]
    if isinstance(value, (int, float, bool)) or value is None:
        raise ConfigError(f"{key}={value!r}: give a name or a list of names")
    return [str(value)] if isinstance(value, str) else [str(v) for v in value]


def is_user_error(err: BaseException) -> bool:
    """The project's own errors about input (they all derive from ValueError), missing files,
    and Hydra's composition errors (a misspelt key, a bad value)."""
    return isinstance(err, (FileNotFoundError, ConfigCompositionException)) or (
        isinstance(err, ValueError) and type(err).__module__.startswith("vdemo."))


@contextmanager
def user_errors():
    """End the script with ``error: <message>`` on a user error; anything else propagates."""
    try:
        yield
    except Exception as err:
        if not is_user_error(err):
            raise
        sys.exit(f"error: {err}")


def run_cli(main, argv: list[str]):
    with user_errors():
        return main(argv)
