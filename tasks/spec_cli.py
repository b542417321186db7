"""``tamp spec``: the task spec's schema and checks.

- ``tamp spec schema [--out FILE]``: the JSON Schema of a task spec, for editors
  (yaml-language-server: ``# yaml-language-server: $schema=PATH`` at the top of a spec);
- ``tamp spec docs [--out FILE]``: the key-by-key reference (the body of docs/task_spec.md);
- ``tamp spec check TASK.yaml...``: validate specs without planning (file:line and key on error).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["main"]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tamp spec", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    schema = sub.add_parser("schema", help="print or write the JSON Schema of a task spec")
    schema.add_argument("--out", type=Path, default=None, help="file to write")
    docs = sub.add_parser("docs", help="print or write the key-by-key reference (markdown)")
    docs.add_argument("--out", type=Path, default=None, help="file to write")
    check = sub.add_parser("check", help="validate task specs without planning")
    check.add_argument("specs", type=Path, nargs="+", help="task spec files")
    args = parser.parse_args(argv)

    from tasks.spec import load_task_spec, spec_json_schema, spec_reference

    if args.command in ("schema", "docs"):
        text = (
            json.dumps(spec_json_schema(), indent=2) + "\n"
            if args.command == "schema"
            else spec_reference() + "\n"
        )
        if args.out is None:
            sys.stdout.write(text)
        else:
            args.out.write_text(text, encoding="utf-8")
            print(f"wrote {args.out}")
        return 0
    for path in args.specs:
        spec = load_task_spec(path)
        spec.start_q()  # the robot and the start are checked too
        goal = ", ".join(map(str, spec.goal))
        print(f"{path}: ok: {len(spec.objects)} objects, {len(spec.regions)} regions, goal {goal}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
