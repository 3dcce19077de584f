"""One deployment table from an evaluate_tasks run split into parts (e.g. by multirun).

    python scripts/evaluate_tasks.py -m experiment=pick_and_place objects=[cylinder,cube],[wine_glass,water_bottle]
    python scripts/combine_task_tables.py runs/pick_and_place multirun/DATE/TIME/0 multirun/DATE/TIME/1

Writes results.csv, operators.csv, table.md and chart.png into the first argument's folder.
"""

import argparse
from pathlib import Path

from vdemo.deploy import evaluation as ev


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="folder for the combined files")
    parser.add_argument("runs", type=Path, nargs="+", help="evaluate_tasks run folders of one experiment")
    args = parser.parse_args(argv)
    policies = {ev.run_policy(run) for run in args.runs}
    if len(policies) != 1:
        raise SystemExit(f"runs with different policies: {sorted(policies)}")
    stamps = {ev.run_stamp(run) for run in args.runs}
    if len(stamps) != 1:
        raise SystemExit(f"runs made with different code or skills: {sorted(stamps)}")
    experiment, df, operators = ev.combine_runs(args.runs)
    print(ev.write_tables(experiment, df, operators, args.out, policies.pop(), stamp=stamps.pop()))
    print(f"wrote {args.out}/results.csv, operators.csv, table.md, chart.png ({len(df)} episodes)")


if __name__ == "__main__":
    main()
