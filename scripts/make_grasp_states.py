"""Write the grasp end-state dataset the place task starts from, using the scripted operator.

    python scripts/make_grasp_states.py n=200 out=data/grasp_states/scripted
"""

import sys

from omegaconf import OmegaConf

from vdemo.collectors.end_states import collect_grasp_end_states
from vdemo.config import load_config
from vdemo.envs.grasp_states import save_grasp_states


def main(argv: list[str]) -> None:
    opts = OmegaConf.from_dotlist([a for a in argv if a.split("=")[0] in ("n", "out")])
    rest = [a for a in argv if a.split("=")[0] not in ("n", "out")]
    cfg = load_config(["task=grasp", "stage=random_height", *rest])
    n = int(opts.get("n", 200))
    out = opts.get("out", "data/grasp_states/scripted")
    records, episodes = collect_grasp_end_states(cfg, n, seed=int(cfg.seed))
    save_grasp_states(out, records, source=f"scripted operator, {n} successes in {episodes} episodes")
    print(f"wrote {len(records)} grasp end states ({episodes} episodes) to {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
