import os
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
os.environ.setdefault("MUJOCO_GL", "egl")
# finished test runs register themselves here, not in the user's runs/latest
os.environ["VDEMO_REGISTRY"] = tempfile.mkdtemp(prefix="vdemo-registry-")
_menagerie = ROOT.parent / "shared" / "menagerie"
if _menagerie.is_dir():
    os.environ.setdefault("MENAGERIE_ROOT", str(_menagerie))


@pytest.fixture
def make_cfg():
    from vdemo.config import load_config

    def make(*overrides):
        return load_config(list(overrides))

    return make
