"""``tamp view FILE [--port N] [--no-browser]``: show a solution file in the web viewer.

The server listens on 127.0.0.1 only; it runs until Ctrl-C. ``tasks/cli.py`` routes
``tamp view`` here.
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading
import webbrowser

from tamp.errors import TampError

__all__ = ["main"]

log = logging.getLogger(__name__)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tamp view",
        description="Show a solution file (tamp-solution/1) in the web viewer on 127.0.0.1.",
    )
    parser.add_argument("file", help="the solution file (JSON) to show")
    parser.add_argument(
        "--port", type=int, default=8080, help="port to serve on (default 8080; 0: any free one)"
    )
    parser.add_argument(
        "--no-browser", action="store_true", help="do not open a browser, only print the URL"
    )
    parser.add_argument(
        "--solution", type=int, default=0, help="index of the solution to show first (default 0)"
    )
    parser.add_argument("--play", action="store_true", help="start playing at once")
    parser.add_argument(
        "--environment-map",
        action="store_true",
        help="image-based lighting (nicer with a GPU; slow with software rendering)",
    )
    parser.add_argument("--shadows", action="store_true", help="cast shadows")
    return parser


def main(argv: list[str] | None = None, *, stop: threading.Event | None = None) -> int:
    """Run the viewer until Ctrl-C (or until ``stop`` is set); returns the exit code: 0, 1 for
    a file that cannot be shown, 2 for bad arguments."""
    args = _parser().parse_args(sys.argv[1:] if argv is None else argv)
    if not 0 <= args.port <= 65535:
        print(f"tamp view: error: --port must be in 0..65535, got {args.port}", file=sys.stderr)
        return 2
    from tamp.solution_file import read_solution_file

    try:
        solution_file = read_solution_file(args.file)
        if solution_file.solutions and not 0 <= args.solution < len(solution_file.solutions):
            print(
                f"tamp view: error: --solution {args.solution}: the file has "
                f"{len(solution_file.solutions)} solution(s)",
                file=sys.stderr,
            )
            return 2
        from web_viewer.app import Viewer
        from web_viewer.physics import read_physics

        viewer = Viewer(
            solution_file,
            port=args.port,
            environment_map=args.environment_map,
            shadows=args.shadows,
            physics=read_physics(args.file),
        )
    except TampError as error:
        print(f"tamp view: error: {error}", file=sys.stderr)
        return 1
    try:
        if solution_file.solutions:
            viewer.select(args.solution)
        if args.play:
            viewer.play()
        print(f"tamp view: {args.file} at {viewer.url} (Ctrl-C to stop)", flush=True)
        if not args.no_browser:
            webbrowser.open(viewer.url)
        waiter = stop if stop is not None else threading.Event()
        while not waiter.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        viewer.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
