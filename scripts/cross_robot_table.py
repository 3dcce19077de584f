"""One pick-and-place table across robots (or runtime settings): a row per label, the
object x mode cells as columns, whole-task success with 95 % intervals over seeds.

    python scripts/cross_robot_table.py panda=runs/panda_a,runs/panda_b gen3_2f85=runs/gen3

Each label names one or more evaluate_tasks run folders of pick_and_place (a split table's
parts, combined as combine_task_tables.py does); prints the markdown table.
"""

import sys

from vdemo.cli import run_cli
from vdemo.config import ConfigError
from vdemo.deploy import evaluation as ev


def main(argv: list[str]) -> None:
    rows = {}
    for arg in argv:
        label, sep, folders = arg.partition("=")
        if not sep or not folders:
            raise ConfigError(f"{arg!r}: give label=<run folder>[,<run folder>...]")
        experiment, df, _ = ev.combine_runs(folders.split(","))
        if experiment != "pick_and_place":
            raise ConfigError(f"{label}: {folders} holds a {experiment} run; the table is of pick_and_place")
        rows[label] = df
    if not rows:
        raise ConfigError("give at least one label=<run folder>")
    print(ev.cross_robot_table(rows))


if __name__ == "__main__":
    run_cli(main, sys.argv[1:])
