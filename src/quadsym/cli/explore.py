"""quadsym explore: the design studio in the browser, live on the exact kernels."""

from __future__ import annotations

import ipaddress
import secrets
import signal
import socket
import webbrowser

from quadsym.cli import options
from quadsym.cli.output import Outputs

NAME = "explore"
HELP = "the design studio in the browser: every field a knob, the forces, machine, limit speed and motors live"
EXAMPLES = """examples:
  quadsym explore                                the paper's robot; opens the default browser
  quadsym explore --robot my.toml --swing-z septic --no-browser
  quadsym explore --host 0.0.0.0 --basic-auth PASSWORD
                                                 serve other machines too, behind a password"""
# The page is the output: no --out.
WRITES_FILES = False
STEPS = True  # the explorer draws a crossing and says which studies it leaves out there
# Ctrl-C is how the server stops: not an error.
INTERRUPTED = "explore stopped"
# Ports a user may ask for (0: any free one).
MAX_PORT = 65535


def add_arguments(parser) -> None:
    parser.add_argument(
        "--port", type=int, default=5006, metavar="N", help="port to serve on, 0 for any free one (default 5006)"
    )
    parser.add_argument(
        "--host", default="127.0.0.1", metavar="ADDRESS", help="address to bind (default 127.0.0.1, this machine only)"
    )
    parser.add_argument("--no-browser", action="store_true", help="do not open a browser; just print the address")
    parser.add_argument(
        "--basic-auth",
        metavar="PASSWORD",
        help="ask every browser for this password (or, given a file, one 'user:password' per line); "
        "needed to serve an address other than this machine's, unless --insecure",
    )
    parser.add_argument(
        "--cookie-secret",
        metavar="SECRET",
        help="the secret signing the login cookie (default: a new random one each run, so a restart logs out)",
    )
    parser.add_argument(
        "--insecure",
        action="store_true",
        help="serve an address other than this machine's without a password: anyone who reaches it can use it",
    )


def check_address(host: str, port: int) -> None:
    """Refuse an address that cannot be served, in one line, before the server tries it."""
    try:
        with socket.create_server((host, port)):
            pass
    except OSError as exc:
        raise OSError(
            f"cannot serve on {host}:{port}: {exc.strerror or exc}; choose another port with --port (0: any free one)"
        ) from None


def is_loopback(host: str) -> bool:
    """True for an address only this machine reaches (localhost, 127.x.x.x, ::1)."""
    if host.lower() in ("localhost", "localhost."):
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False  # a host name: it may resolve beyond this machine


def access(host: str, basic_auth: str | None, cookie_secret: str | None, insecure: bool) -> tuple[dict, str]:
    """Panel's authentication options and the one-line notice of who may use the page;
    a non-loopback address without a password is refused unless ``insecure``."""
    if cookie_secret is not None and basic_auth is None:
        raise ValueError("--cookie-secret signs the login of --basic-auth: give --basic-auth too")
    if basic_auth is not None:
        if not basic_auth.strip():
            raise ValueError("--basic-auth must not be empty")
        if insecure:
            raise ValueError("--insecure and --basic-auth contradict each other: give one")
        auth = {"basic_auth": basic_auth, "cookie_secret": cookie_secret or secrets.token_urlsafe(32)}
        return auth, "every browser is asked for the --basic-auth password"
    if is_loopback(host):
        return {}, "this machine only"
    if not insecure:
        raise ValueError(
            f"--host {host} serves the design studio to the network: give --basic-auth PASSWORD, "
            "or --insecure to serve it without one"
        )
    return {}, "WITHOUT a password (--insecure): anyone who reaches this address can use it"


def run(args):
    from quadsym.explore import require_panel

    require_panel()
    from quadsym.explore.server import make_server, url_of
    from quadsym.present.links import Design

    if not 0 <= args.port <= MAX_PORT:
        raise ValueError(f"--port must be from 0 to {MAX_PORT}, got {args.port}")
    robot, gait, _ = options.robot_and_gait(args)
    split = options.split_value(args)
    design = Design(robot, gait, split.criterion, split.stiffness, split.lateral, split.mu)
    auth, who = access(args.host, args.basic_auth, args.cookie_secret, args.insecure)
    check_address(args.host, args.port)
    server = make_server(design, args.host, args.port, auth)
    url = url_of(server)
    # Ctrl-C stops the server's loop from the signal handler, then ends the run as in
    # every command.  A KeyboardInterrupt raised wherever the main thread happens to be
    # can land in a weakref callback during garbage collection, where Python prints
    # and drops it: the server then never stopped.
    interrupted = []

    def stop(signum, frame) -> None:
        interrupted.append(signum)
        server.io_loop.add_callback(server.io_loop.stop)  # call_soon_threadsafe: safe from a signal handler

    signal.signal(signal.SIGINT, stop)
    server.start()
    print(f"quadsym explore: serving {url} (Ctrl-C stops it)", flush=True)
    print(f"quadsym explore: access: {who}", flush=True)
    if not args.no_browser:
        webbrowser.open(url)
    try:
        server.io_loop.start()
    finally:
        server.stop()
    if interrupted:
        raise KeyboardInterrupt
    return Outputs(), []
